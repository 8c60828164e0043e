#!/usr/bin/env bash
# Type-checks the package with mypy, then pyright (basic); settings in pyproject.toml.
#   bash tools/typecheck.sh
# Both see the package as it installs: snhc/content, snhc/engine, ... are links to the design's
# folders (content/, engine/, ...), so `mypy -p snhc` and pyright need nothing else.
# pyright is the npm package that `bash tools/setup.sh test` puts in .node/ (no downloads here).
set -euo pipefail
cd "$(dirname "$0")/.."
.venv/bin/mypy -p snhc
pyright=.node/node_modules/.bin/pyright
if [ ! -x "$pyright" ]; then
  echo "typecheck: $pyright is missing: run bash tools/setup.sh test" >&2
  exit 1
fi
"$pyright"
