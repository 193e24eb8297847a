"""The ``spinflight`` command line: one module per subcommand, each with ``register(subparsers)``.

Every subcommand that computes numbers takes ``--json`` (one JSON object on stdout) and, where a
picture helps, ``--plot FILE.png``. Bad input ends with a one-line message and exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence
from typing import NoReturn

#: Subcommand modules of this package, in the order ``spinflight --help`` lists them.
COMMANDS: tuple[str, ...] = ("simulate", "tolerance", "map", "dispersion", "compare", "fit", "fmu", "track", "spin")


class CommandError(Exception):
    """A problem with the user's request, reported as one line without a traceback."""


class _Parser(argparse.ArgumentParser):
    """Reports option errors in one line (with a pointer to --help), not the usage block."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    from .. import __version__

    parser = _Parser(
        prog="spinflight",
        description="Flight of spinning balls: simulate, analyse tolerances, compare with "
        "tracked flights, export an FMU.",
    )
    parser.add_argument("--version", action="version", version=f"spinflight {__version__}")
    sub = parser.add_subparsers(
        dest="command", metavar="COMMAND", required=True, parser_class=_Parser
    )
    for name in COMMANDS:
        importlib.import_module(f"{__name__}.{name}").register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except BrokenPipeError:
        # The reader went away (e.g. `| head`): stop quietly, like other Unix tools.
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except (ValueError, CommandError, OSError) as exc:
        print(f"spinflight {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("spinflight: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
