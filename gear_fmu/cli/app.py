"""Parse, dispatch and report: the one place where an exception becomes a one-line message and an exit status."""

from __future__ import annotations

import argparse
import os
import sys
import warnings

from gear_fmu.cli import dynamics_commands, fmu_commands, pair_commands
from gear_fmu.cli.fmu_commands import cmd_build
from gear_fmu.cli.options import _add_build_arguments, _Parser


def build_parser(prog: str = "gear-fmu") -> argparse.ArgumentParser:
    """The parser of ``gear-fmu`` with its commands, in the order ``--help`` lists them."""
    from gear_fmu import __version__

    parser = _Parser(
        prog=prog,
        description="Spur-gear mesh stiffness with extended tooth contact (Zheng et al. 2022) and its FMI co-simulation FMU.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    pair_commands.add_commands(sub)
    fmu_commands.add_build_command(sub)
    dynamics_commands.add_commands(sub)
    fmu_commands.add_tool_commands(sub)
    return parser


def _errors():
    """The exceptions that are a user's input problem: reported in one line, exit status 2."""
    from fmpy.fmi1 import FMICallException

    from gear_fmu.export.cache import CacheError
    from gear_fmu.export.native_export import NativeBuildError
    from gear_fmu.systems.host import FMUInitializationError
    from model import ContactRatioError, PairError

    return (
        PairError,
        ContactRatioError,
        ValueError,
        FileNotFoundError,
        KeyError,
        NativeBuildError,
        CacheError,
        FMUInitializationError,
        FMICallException,
        OSError,
    )


def _one_line(exc: BaseException) -> str:
    text = exc.args[0] if isinstance(exc, KeyError) and exc.args else str(exc)
    if isinstance(exc, OSError) and exc.filename and exc.strerror:
        text = f"{exc.filename}: {exc.strerror}"
    return " ".join(str(text).split())


def _run(parser: argparse.ArgumentParser, argv: list[str] | None, prog: str) -> int:
    args = parser.parse_args(argv)

    def show(message, category, filename, lineno, file=None, line=None):
        print(f"{prog}: warning: {' '.join(str(message).split())}", file=sys.stderr)

    with warnings.catch_warnings():
        warnings.simplefilter("default")
        warnings.showwarning = show
        try:
            status = args.func(args)
            sys.stdout.flush()
            return status
        except BrokenPipeError:  # the reader went away (| head): stop quietly
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
            return 141
        except _errors() as exc:
            print(f"{prog}: error: {_one_line(exc)}", file=sys.stderr)
            return 2
        except KeyboardInterrupt:
            print(f"{prog}: interrupted", file=sys.stderr)
            return 130
        except Exception as exc:  # noqa: BLE001 - a CLI never shows a traceback
            if os.environ.get("GEAR_FMU_DEBUG"):
                raise
            print(
                f"{prog}: error: internal error ({type(exc).__name__}: {_one_line(exc)}); please report it "
                "(GEAR_FMU_DEBUG=1 shows the traceback)",
                file=sys.stderr,
            )
            return 70


def main(argv: list[str] | None = None) -> int:
    """``gear-fmu``: returns the exit status."""
    return _run(build_parser(), argv, "gear-fmu")


def build_script_main(argv: list[str] | None = None) -> int:
    """``python build_fmu.py PAIR ...``: the build command on its own."""
    parser = _Parser(prog="build_fmu.py", description="Build the gear-mesh FMU of a spur pair.")
    _add_build_arguments(parser)
    parser.set_defaults(func=cmd_build)
    return _run(parser, argv, "build_fmu.py")
