"""The `snhc` command: one entry point, one module per subcommand under tools/commands/.

Subcommand modules are imported only when chosen, so `snhc play` never pays for torch and
`snhc --help` starts instantly. Each module has a docstring (its help), `add_arguments(parser)`
and `run(args) -> int`.
"""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys
import threading

from snhc.content.errors import SnhcError
from snhc.content.printable import printable

# name -> (module, one-line help). The help is repeated here so `snhc --help` imports nothing.
# Modules are under snhc.tools.commands.
COMMANDS: dict[str, tuple[str, str]] = {
    "convert": ("convert", "convert a VRML/X3D H-Anim model into a content pack"),
    "info": ("info", "describe a body: a content pack, a model or an avatar"),
    "bap-info": ("bap_info", "describe a .bap file (or the BAPs a .bvh or .vrma becomes)"),
    "play": ("play", "play a motion (.bap, .bvh, .vrma) in a window"),
    "render": ("render", "render a motion (.bap, .bvh, .vrma) to video, GIF or PNG frames"),
    "track": ("track", "track a head in a video or camera and emit head BAPs"),
    "demo": ("demo", "the main job: the built-in animation on the built-in avatar"),
    "export": ("export", "export a motion (.bap, .bvh, .vrma) as glTF, BVH, .vrma or .bap"),
    "stream": ("stream", "stream a motion (.bap, .bvh, .vrma) to a VMC receiver (OSC/UDP)"),
}


def build_parser(argv: list[str]) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="snhc",
        description="MPEG-4 SNHC body animation: content tools, a .bap player and a head tracker.",
        epilog="Run `snhc COMMAND --help` for the options of one command.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    chosen = next((a for a in argv if not a.startswith("-")), None)
    for name, (module, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        if name == chosen:
            mod = importlib.import_module(f"snhc.tools.commands.{module}")
            p.description = (mod.__doc__ or help_text).strip()
            p.formatter_class = argparse.RawDescriptionHelpFormatter
            mod.add_arguments(p)
            p.set_defaults(_run=mod.run, _parser=p)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parser = build_parser(argv)
    args, unknown = parser.parse_known_args(argv)
    if unknown:  # a usage error shows the usage of the command it was typed for
        getattr(args, "_parser", parser).error(f"unrecognized arguments: {' '.join(unknown)}")
    if not getattr(args, "_run", None):
        parser.print_help()
        return 0 if not argv else 2
    # SIGTERM stops a command as Ctrl-C does (the main thread alone can take signals)
    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _terminate) if main_thread else None
    try:
        return int(args._run(args) or 0)
    except SnhcError as exc:
        # the message may quote a file's text: no terminal escape of it reaches the terminal
        print(f"snhc {args.command}: error: {printable(str(exc))}", file=sys.stderr)
        return 1
    except Terminated:
        print(f"snhc {args.command}: terminated", file=sys.stderr)
        return 128 + signal.SIGTERM
    except KeyboardInterrupt:
        print(f"snhc {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `snhc bap-info x.bap | head`: the reader left, nothing is wrong
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, previous)


class Terminated(KeyboardInterrupt):
    """SIGTERM (`timeout`, `kill`, a service manager) stops a command as Ctrl-C does: what
    cleans up after Ctrl-C (staged outputs dropped, the tracker's partials kept) runs."""


def _terminate(signum: int, frame: object) -> None:
    raise Terminated


if __name__ == "__main__":
    sys.exit(main())
