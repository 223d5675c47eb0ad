"""The ``gear-fmu sweep`` command."""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

from .build import DEFAULT_TORQUE_RANGE
from .cache import cached_fmu

__all__ = ["add_sweep_arguments", "run_sweep_command", "write_csv"]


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
