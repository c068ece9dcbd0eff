"""The `hybridverify` command: a thin argparse face over the Python API.

Each subcommand lives in its own module under ``hybridverify.cli`` and exposes
``register(subparsers)`` (adds its parser and sets ``func``) and a ``run(args) -> int``.
Exit codes: 0 all properties hold, 1 a property is violated (or unknown), 2 bad input or usage.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from hybridverify import __version__
from hybridverify.cli.args import attach_negative_values
from hybridverify.errors import InputError

# Subcommand modules, in the order `--help` lists them.  A module that does not exist yet is
# skipped, so the CLI grows with the package.
SUBCOMMANDS = ("check", "simulate", "reach", "certify", "verify", "list", "table",
               "campaign")


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors on one line with exit code 2, and takes a value that
    begins with a minus after a value-taking flag (``--auv-position -60,25,-8``), for every
    subcommand (each is a ``_Parser``)."""

    def parse_known_args(self, args=None, namespace=None):
        tokens = sys.argv[1:] if args is None else list(args)
        value_flags = {flag for action in self._actions if action.nargs in (None, 1)
                       for flag in action.option_strings}
        return super().parse_known_args(attach_negative_values(tokens, value_flags), namespace)

    def error(self, message: str) -> None:  # pragma: no cover - exercised through the CLI
        self.exit(2, f"hybridverify: error: {message} (see `hybridverify --help`)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="hybridverify",
                     description="Formal verification of hybrid systems and reach sets for "
                                 "AUV docking under ocean currents.")
    parser.add_argument("--version", action="version", version=f"hybridverify {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in SUBCOMMANDS:
        try:
            module = importlib.import_module(f"hybridverify.cli.cmd_{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"hybridverify.cli.cmd_{name}":
                continue
            raise
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return 2
    try:
        return int(args.func(args))
    except InputError as exc:
        print(f"hybridverify: error: {exc.one_line()}", file=sys.stderr)
        return 2
    except BrokenPipeError:   # stdout closed early (| head): not an error of ours
        try:
            sys.stdout = open(os.devnull, "w")
        except OSError:
            pass
        return 0
    except KeyboardInterrupt:
        print("hybridverify: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
