"""The ``retailmap`` command line: one subcommand per job.

Each subcommand lives in its own module with ``register(subparsers)``, which adds the parser and sets
``func`` to a function ``(args) -> int``. This module only dispatches and maps library errors to exit codes:
``0`` success, ``1`` a job that could not be done, ``2`` bad input, ``130`` interrupted.
"""

from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Sequence

from .. import __version__
from ..errors import InputError, RetailmapError
from . import (
    atsp_cmd,
    catalog_cmd,
    changes_cmd,
    demo_cmd,
    drpp_cmd,
    evaluate_cmd,
    find_cmd,
    history_cmd,
    maps_cmd,
    plan_cmd,
    process_cmd,
    recognize_cmd,
    serve_cmd,
    shelves_cmd,
    simulate_cmd,
    upload_cmd,
)

_MODULES = (
    demo_cmd,
    simulate_cmd,
    maps_cmd,
    shelves_cmd,
    plan_cmd,
    catalog_cmd,
    recognize_cmd,
    process_cmd,
    evaluate_cmd,
    history_cmd,
    changes_cmd,
    find_cmd,
    atsp_cmd,
    drpp_cmd,
    upload_cmd,
    serve_cmd,
)


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser with every subcommand registered."""
    parser = argparse.ArgumentParser(
        prog="retailmap",
        description="Department maps of retail stores from a shelf-scanning robot's runs.",
    )
    parser.add_argument("--version", action="version", version=f"retailmap {__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more log output (-vv for debug)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module in _MODULES:
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help(sys.stderr)
        return 2
    level = logging.WARNING - 10 * min(int(args.verbose), 2)
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    try:
        return int(args.func(args))
    except InputError as exc:
        print(f"retailmap {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except RetailmapError as exc:
        print(f"retailmap {args.command}: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"retailmap {args.command}: interrupted", file=sys.stderr)
        return 130
