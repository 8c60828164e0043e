#!/usr/bin/env bash
# Type-checks the whole package with mypy (settings: [tool.mypy] in pyproject.toml).
#   bash tools/typecheck.sh [mypy options]
# setup.py maps folders onto subpackages (content/ installs as snhc.content, ...), which mypy
# cannot follow through the editable install. So this builds the package as mypy should see it:
# build/typecheck/snhc/ with snhc's own files and links to the part folders, then runs
# `mypy -p snhc` on that tree.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"
tree=build/typecheck
rm -rf "$tree"
mkdir -p "$tree/snhc"
for f in snhc/*.py; do
  ln -s "$root/$f" "$tree/snhc/$(basename "$f")"
done
for part in content engine tracker tools; do
  ln -s "$root/$part" "$tree/snhc/$part"
done
mypy="${MYPY:-.venv/bin/mypy}"
cd "$tree"
exec "$root/$mypy" --config-file "$root/pyproject.toml" --cache-dir "$root/build/mypy-cache" \
  -p snhc "$@"
