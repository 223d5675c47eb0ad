"""The ``gear-fmu sweep`` command and the FMU cache it builds into."""

from __future__ import annotations

import csv
import hashlib
import json
import os
import sys
from dataclasses import asdict
from importlib import resources
from pathlib import Path

from .build import DEFAULT_TORQUE_RANGE, DEFAULT_TORQUES, build_fmu

__all__ = ["cached_fmu", "add_sweep_arguments", "run_sweep_command", "write_csv"]


def cache_dir() -> Path:
    """Where built FMUs are cached: $GEAR_FMU_CACHE, else ~/.cache/gear-fmu."""
    base = os.environ.get("GEAR_FMU_CACHE")
    return Path(base) if base else Path.home() / ".cache" / "gear-fmu"


def _runtime_code(runtime: str) -> str:
    """The source text of a runtime, part of the cache key."""
    if runtime == "native":
        from .native_export import runtime_digest

        return runtime_digest()
    files = resources.files("gear_fmu.runtime")
    return "".join(files.joinpath(n).read_text(encoding="utf-8") for n in ("slave.py", "kernel.py"))


def cached_fmu(pair, torque_range=DEFAULT_TORQUE_RANGE, torques: int = DEFAULT_TORQUES, runtime: str = "python",
               fmi_version: int = 2) -> Path:
    """The FMU of a pair, built once and reused (keyed by the pair, the table grid, the runtime and its code)."""
    from . import __version__

    key = json.dumps({"pair": asdict(pair), "range": list(torque_range), "n": torques, "v": __version__,
                      "runtime": runtime, "fmi": fmi_version, "code": _runtime_code(runtime)}, sort_keys=True)
    digest = hashlib.sha256(key.encode()).hexdigest()[:16]
    suffix = "" if runtime == "python" else f"-{runtime}-fmi{fmi_version}"
    path = cache_dir() / f"{pair.name}{suffix}-{digest}.fmu"
    if not path.is_file():
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        build_fmu(pair, tmp, torque_range, torques, runtime=runtime, fmi_version=fmi_version)
        os.replace(tmp, path)  # atomic: parallel workers never see a half-written FMU
    return path


def add_sweep_arguments(p) -> None:
    from .sweep import SweepSettings

    d = SweepSettings()
    p.add_argument("source", nargs="?", default="B-1.37", metavar="PAIR_OR_FMU",
                   help="built-in pair, TOML file or a built .fmu (default B-1.37)")
    p.add_argument("--torque", type=float, default=170.0, help="pinion torque T [N.m] (default 170)")
    p.add_argument("--fmin", type=float, default=d.fmin, help=f"lowest mesh frequency [Hz] (default {d.fmin:g})")
    p.add_argument("--fmax", type=float, default=d.fmax, help=f"highest mesh frequency [Hz] (default {d.fmax:g})")
    p.add_argument("--steps", type=int, default=d.steps, help=f"frequency steps per branch (default {d.steps})")
    p.add_argument("--direction", choices=["up", "down", "both"], default="both", help="sweep direction (default both)")
    p.add_argument("--via", choices=["fmu", "direct"], default="fmu",
                   help="through the FMU with fmpy (default) or the Python slave in this process (python runtime only)")
    p.add_argument("--no-etc", action="store_true", help="use the stiffness without extended tooth contact")
    p.add_argument("--transient-cycles", type=int, default=d.transient_cycles, help=f"cycles before recording (default {d.transient_cycles})")
    p.add_argument("--recorded-cycles", type=int, default=d.recorded_cycles, help=f"cycles recorded (default {d.recorded_cycles})")
    p.add_argument("--samples-per-cycle", type=int, default=d.samples_per_cycle, help=f"samples per recorded cycle (default {d.samples_per_cycle})")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", default=[],
                   help="override a pair field (for a pair) or set an FMU parameter (for an .fmu), e.g. half_backlash=2e-5")
    p.add_argument("--json", action="store_true", help="print one JSON object (SI units)")
    p.add_argument("--csv", metavar="FILE", help="write the tidy table of both branches")
    p.add_argument("--plot", metavar="FILE.png", help="plot both branches with f_n and its fractions marked")
    p.add_argument("--torque-range", nargs=2, type=float, metavar=("MIN", "MAX"), default=list(DEFAULT_TORQUE_RANGE),
                   help="torque range of the stiffness table when building from a pair [N.m]")
    from .build import add_runtime_arguments

    add_runtime_arguments(p)


def write_csv(rows: list[dict], path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    return path


def run_sweep_command(args) -> int:
    from model import load_pair
    from model.pair import parse_overrides

    from .sweep import SweepSettings, run_sweep

    settings = SweepSettings(
        fmin=args.fmin, fmax=args.fmax, steps=args.steps, direction=args.direction,
        transient_cycles=args.transient_cycles, recorded_cycles=args.recorded_cycles, samples_per_cycle=args.samples_per_cycle,
    )
    overrides = parse_overrides(args.set)
    parameters = {}
    if str(args.source).endswith(".fmu"):
        if not Path(args.source).is_file():
            raise FileNotFoundError(f"FMU not found: {args.source}")
        if args.runtime != "python" or args.fmi != 2:
            raise ValueError("--runtime and --fmi choose how to build a pair's FMU; a built .fmu is swept as it is")
        fmu, parameters = Path(args.source), overrides
    else:
        if args.runtime == "native" and args.via == "direct":
            raise ValueError("--via direct runs the Python slave in this process; sweep the native FMU with --via fmu")
        fmu = cached_fmu(load_pair(args.source, overrides), tuple(args.torque_range), runtime=args.runtime,
                         fmi_version=args.fmi)
    result = run_sweep(fmu, args.torque, settings, via=args.via, etc=not args.no_etc, parameters=parameters,
                       progress=sys.stderr.isatty() and not args.json)
    if args.csv:
        write_csv(result.rows(), args.csv)
    if args.plot:
        from .plots import plot_sweep

        plot_sweep(result, args.plot)
    if args.json:
        print(json.dumps(result.to_dict()))
    else:
        print(f"{result.pair} at T = {result.torque:g} N.m, ETC {'on' if result.etc else 'off'}, via {result.via}: "
              f"f_n = {result.natural_frequency:.0f} Hz, {settings.steps} steps {settings.fmin:g}-{settings.fmax:g} Hz")
        for b in result.branches():
            i = int(b.arms.argmax())
            print(f"  {b.direction:4s}: peak A_rms {b.arms[i] * 1e6:.2f} um at {b.mesh_frequency[i]:.0f} Hz; "
                  f"teeth apart at {int(b.separation.sum())} steps, back-flank contact at {int(b.back_contact.sum())}")
        print(f"  sweep took {result.elapsed_seconds:.2f} s (FMU {fmu})")
        for label, path in (("csv", args.csv), ("plot", args.plot)):
            if path:
                print(f"  {label}: {path}")
    return 0
