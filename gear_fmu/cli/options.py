"""The options several commands share, the one-line usage errors, and the pair and output arguments."""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import NoReturn

DEFAULT_TORQUE = 170.0


class UsageError(ValueError):
    """A command-line value that cannot work; the message says which and why."""


class _Parser(argparse.ArgumentParser):
    """argparse with the project's one-line errors: ``gear-fmu: error: ...`` and a pointer to --help,
    instead of the whole usage (the subcommands' parsers are of this class too)."""

    def error(self, message: str) -> NoReturn:
        root = self.prog.split()[0]
        self.exit(2, f"{root}: error: {' '.join(message.split())} (see '{self.prog} --help')\n")


def _torque_option(p: argparse.ArgumentParser, help_text: str, default: float | None = DEFAULT_TORQUE) -> None:
    p.add_argument("--torque", type=float, default=default, help=help_text)


def _set_option(p: argparse.ArgumentParser, help_text: str) -> None:
    p.add_argument("--set", action="append", metavar="KEY=VALUE", default=[], help=help_text)


def _source_and_range_options(p: argparse.ArgumentParser) -> None:
    """PAIR_OR_FMU, --torque, --fmin and --fmax of the commands that run an FMU over frequency."""
    p.add_argument(
        "source",
        nargs="?",
        default="B-1.37",
        metavar="PAIR_OR_FMU",
        help="built-in pair, TOML file or a built .fmu (default B-1.37)",
    )
    _torque_option(
        p,
        "pinion torque T [N.m] (default 170, or just below the torque at which four pairs would share a pair's load; "
        "for an .fmu its nominal torque)",
        default=None,
    )
    p.add_argument(
        "--fmin",
        type=float,
        default=None,
        help="lowest mesh frequency [Hz] (default 0.2 f_n at the torque, cut to one digit: 500 for B-1.37)",
    )
    p.add_argument(
        "--fmax",
        type=float,
        default=None,
        help="highest mesh frequency [Hz] (default 1.2 f_n, rounded up to two digits: 3500 for B-1.37)",
    )


def _torque_range_option(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--torque-range",
        nargs=2,
        type=float,
        metavar=("MIN", "MAX"),
        default=None,
        help="|T| range of the FMU's stiffness table [N.m] (default: up to the torque whose nominal contact "
        "stress is 1.5 GPa for steel, capped below the torque at which four pairs would share the load, from 1 %% "
        "of that, and widened to cover --torque)",
    )


def _runtime_options(p: argparse.ArgumentParser) -> None:
    from gear_fmu.export.build import RUNTIMES

    p.add_argument(
        "--runtime",
        choices=RUNTIMES,
        default="python",
        help="FMU run time: the PythonFMU slave (default, the reference) or plain C (no Python needed)",
    )
    p.add_argument(
        "--fmi", type=int, choices=[2, 3], default=2, help="FMI version (3 needs --runtime native; default 2)"
    )


PAIR_SET_HELP = "override a field of the pair, e.g. bore_radius=0.03 (both bodies) or pinion.addendum=0.9"


def _add_build_arguments(p: argparse.ArgumentParser) -> None:
    from gear_fmu.export.build import DEFAULT_RANGE_TORQUES, DEFAULT_TORQUES

    p.add_argument("pair", help="built-in pair name (see 'gear-fmu pairs') or path to a TOML file")
    p.add_argument("-o", "--output", metavar="FILE.fmu", help="where to write the FMU (default GearMesh_<pair>.fmu)")
    _torque_range_option(p)
    p.add_argument(
        "--torques",
        type=int,
        default=None,
        help=f"torque grid points (default {DEFAULT_RANGE_TORQUES} over the default range, {DEFAULT_TORQUES} over "
        "a --torque-range)",
    )
    _set_option(p, PAIR_SET_HELP)
    _runtime_options(p)
    p.add_argument("--source-only", action="store_true", help="native runtime: write the C sources without a binary")
    p.add_argument(
        "--ports",
        choices=["torque", "coupling"],
        default="torque",
        help="the FMU's layout: torque (default: pinion torque and gear speed in, mass_model chooses who holds the "
        "inertias) or coupling (both shaft speeds and the load torque in, both mesh torques out: a mesh between two "
        "shaft models; FMI 2.0, Model Exchange too with --runtime native)",
    )
    p.add_argument(
        "--platforms",
        metavar="LIST",
        default=None,
        help="platforms to compile for, comma-separated FMI 3.0 tuples or 'all': x86_64-linux, "
        "aarch64-linux, x86_64-windows, x86_64-darwin, aarch64-darwin (default: this machine's); "
        "the native binaries, or the python runtime's kernel library",
    )
    p.add_argument(
        "--no-kernel-library",
        action="store_true",
        help="python runtime: leave out the kernel compiled as a C library (the FMU then compiles its "
        "kernel with numba, cached on disk; by default the library is built when a C compiler is found)",
    )


def _pair_source(text: str, command: str) -> str:
    if str(text).lower().endswith(".fmu"):
        raise UsageError(
            f"'{command}' takes a gear pair (a built-in name or a .toml file), not an FMU ({text}); "
            "for a built FMU use 'gear-fmu info' or 'gear-fmu sweep'"
        )
    return text


def _output_file(path: str | None, option: str) -> Path | None:
    """A file the command will write: not a directory, and in a folder that exists or can be made."""
    if path is None:
        return None
    target = Path(path)
    if target.is_dir():
        raise UsageError(f"{option} {path} is a directory; give a file name")
    parent = target.parent if str(target.parent) else Path(".")
    existing = next((d for d in (parent, *parent.parents) if d.exists()), Path("."))
    if not existing.is_dir():
        raise UsageError(f"{option} {path}: {existing} is a file, not a folder")
    if not os.access(existing, os.W_OK):
        raise UsageError(f"{option} {path}: the folder {existing} is not writable")
    return target
