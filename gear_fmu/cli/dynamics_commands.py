"""The commands that run the dynamics: sweep and response."""

from __future__ import annotations

import dataclasses
import json
import math
import sys
import warnings
from pathlib import Path

from gear_fmu.cli.fmu_commands import _table_range
from gear_fmu.cli.options import (
    DEFAULT_TORQUE,
    UsageError,
    _output_file,
    _runtime_options,
    _set_option,
    _source_and_range_options,
    _torque_range_option,
)


def add_commands(sub) -> None:
    """The parsers of sweep and response."""
    from gear_fmu.analysis.response import ResponseSettings
    from gear_fmu.analysis.sweep import SweepSettings

    d = SweepSettings()
    p = sub.add_parser("sweep", help="stepped frequency sweep of the FMU (up, down or both) with fmpy")
    _source_and_range_options(p)
    p.add_argument("--steps", type=int, default=d.steps, help=f"frequency steps per branch (default {d.steps})")
    p.add_argument("--direction", choices=["up", "down", "both"], default="both", help="sweep direction (default both)")
    p.add_argument(
        "--via",
        choices=["fmu", "direct"],
        default="fmu",
        help="through the FMU with fmpy (default) or the Python slave in this process (python runtime only)",
    )
    p.add_argument("--no-etc", action="store_true", help="use the stiffness without extended tooth contact")
    p.add_argument(
        "--transient-cycles",
        type=int,
        default=d.transient_cycles,
        help=f"cycles before recording (default {d.transient_cycles})",
    )
    p.add_argument(
        "--recorded-cycles", type=int, default=d.recorded_cycles, help=f"cycles recorded (default {d.recorded_cycles})"
    )
    p.add_argument(
        "--samples-per-cycle",
        type=int,
        default=d.samples_per_cycle,
        help=f"samples per recorded cycle (default {d.samples_per_cycle})",
    )
    _set_option(p, "override a pair field (for a pair) or set an FMU parameter (for an .fmu), e.g. half_backlash=2e-5")
    p.add_argument("--json", action="store_true", help="print one JSON object (SI units)")
    p.add_argument("--csv", metavar="FILE", help="write the tidy table of both branches")
    p.add_argument("--plot", metavar="FILE.png", help="plot both branches with f_n and its fractions marked")
    _torque_range_option(p)
    _runtime_options(p)
    p.set_defaults(func=cmd_sweep)

    r = ResponseSettings()
    p = sub.add_parser(
        "response", help="periodic orbits by shooting and continuation: stable and unstable branches, folds"
    )
    _source_and_range_options(p)
    p.add_argument(
        "--via",
        choices=["fmu", "direct"],
        default="direct",
        help="the Python slave in this process (default, fast) or the FMU through fmpy (reset and initialised "
        "for every period)",
    )
    p.add_argument("--no-etc", action="store_true", help="use the stiffness without extended tooth contact")
    p.add_argument(
        "--cycles", type=int, default=r.cycles, help="mesh cycles per orbit period (default 1; 2: period-doubled)"
    )
    p.add_argument(
        "--samples-per-cycle",
        type=int,
        default=r.samples_per_cycle,
        help=f"samples per cycle for the harmonics (default {r.samples_per_cycle}, as the sweep)",
    )
    p.add_argument(
        "--contact-samples-per-cycle",
        type=int,
        default=r.contact_samples_per_cycle,
        help=f"samples per cycle of the record the contact margins come from (default {r.contact_samples_per_cycle})",
    )
    p.add_argument(
        "--max-step",
        type=float,
        default=r.max_step,
        help=f"largest arclength step in the scaled unknowns (default {r.max_step:g}; smaller: denser curves)",
    )
    _set_option(p, "override a pair field (for a pair) or set an FMU parameter (for an .fmu), e.g. half_backlash=2e-5")
    p.add_argument("--json", action="store_true", help="print one JSON object (SI units): branches and special points")
    p.add_argument("--plot", metavar="FILE.png", help="plot the branches with the stepped sweep over them")
    p.add_argument("--no-sweep", action="store_true", help="with --plot: leave out the stepped sweep")
    p.add_argument(
        "--doubled",
        action="store_true",
        help="switch at every period doubling onto the period-doubled orbits and follow them (JSON key doubled)",
    )
    _torque_range_option(p)
    _runtime_options(p)
    p.set_defaults(func=cmd_response)


def _sweep_source(args):
    """(fmu path, sweep torque, FMU parameters) for a built .fmu or a pair, checked before the sweep."""
    from gear_fmu.export.cache import cached_fmu
    from gear_fmu.fmu_info import tables_from_fmu
    from model import load_pair
    from model.pairfile import parse_overrides

    overrides = parse_overrides(args.set)
    if str(args.source).lower().endswith(".fmu"):
        if args.runtime != "python" or args.fmi != 2 or args.torque_range is not None:
            raise UsageError(
                "--runtime, --fmi and --torque-range choose how a pair's FMU is built; "
                f"{args.source} is swept as it was built"
            )
        fmu = Path(args.source)
        tables = tables_from_fmu(fmu)
        _check_runnable(fmu, tables)
        lo, hi = tables["torque"][0], tables["torque"][-1]
        torque = float(tables["nominal_torque"]) if args.torque is None else args.torque
        if not lo <= abs(torque) <= hi:
            raise UsageError(
                f"--torque {torque:g} N.m is outside the stiffness table of {fmu.name} [{lo:g}, {hi:g}] N.m; "
                f"rebuild it with 'gear-fmu build {_pair_argument(tables)} --torque-range "
                f"{min(lo, abs(torque)):g} {max(hi, abs(torque)):g}'"
            )
        return fmu, torque, overrides
    if args.runtime == "native" and args.via == "direct":
        raise UsageError("--via direct runs the Python slave in this process; sweep the native FMU with --via fmu")
    pair = load_pair(args.source, overrides)
    torque, torque_range = args.torque, None
    from gear_fmu.export.build import DEFAULT_TORQUES, default_table

    torques = DEFAULT_TORQUES
    if torque is None:
        table = default_table(pair)
        top = table.torque_range[1]
        torque = min(DEFAULT_TORQUE, top)
        if torque < DEFAULT_TORQUE:
            warnings.warn(
                f"pair {pair.name}: the default table ends at {top:g} N.m ({table.reason}): sweeping at "
                f"{torque:g} N.m instead of {DEFAULT_TORQUE:g} (choose with --torque)",
                stacklevel=1,
            )
        if args.torque_range is None:
            torque_range, torques = table.torque_range, table.torques  # it holds the default torque already
    elif args.torque_range is None:
        table = default_table(pair, torque)
        torque_range, torques = table.torque_range, table.torques
    if torque_range is None:
        torque_range = _table_range(args.torque_range, torque)
    return cached_fmu(pair, torque_range, torques, runtime=args.runtime, fmi_version=args.fmi), torque, {}


def _pair_argument(tables: dict) -> str:
    """What names an FMU's pair on a command line: the pair file it was built from, or its built-in
    name (quoted for a shell where it needs it)."""
    import shlex

    return shlex.quote(tables.get("pair_file") or tables["pair"])


def _check_runnable(fmu: Path, tables: dict) -> None:
    """An FMU without a binary for this platform (a --source-only build, or one for other platforms)
    cannot be swept here: say how to get one."""
    import fmpy

    platforms = set(fmpy.supported_platforms(str(fmu)))
    if platforms & {fmpy.platform, fmpy.platform_tuple}:
        return
    binaries = sorted(p for p in platforms if p != "c-code")
    rebuild = f"gear-fmu build {_pair_argument(tables)} --runtime native"
    if not binaries:
        raise UsageError(
            f"{fmu} has no binary, so it cannot run here ({fmpy.platform_tuple}): it holds C sources only (built "
            f"with --source-only); rebuild it with '{rebuild}' or compile its sources/ for this platform"
        )
    raise UsageError(
        f"{fmu} has binaries for {', '.join(binaries)} only, not for this platform ({fmpy.platform_tuple}); rebuild "
        f"it with '{rebuild} --platforms {fmpy.platform_tuple},...' or run it there"
    )


def _sweep_range(args, tables: dict, torque: float):
    """(fmin, fmax) [Hz]: as given, else around the FMU's f_n at the sweep torque (sweep.resonance_range);
    a given range that leaves out f_n/4 .. 1.2 f_n warns once."""
    from gear_fmu.analysis.sweep import misses_resonance, resonance_range, table_natural_frequency

    fn = table_natural_frequency(tables, torque, not args.no_etc)
    low, high = resonance_range(fn)
    fmin = low if args.fmin is None else args.fmin
    fmax = high if args.fmax is None else args.fmax
    if (args.fmin is None) != (args.fmax is None) and not fmin < fmax:
        given = f"--fmin {fmin:g}" if args.fmax is None else f"--fmax {fmax:g}"
        raise UsageError(
            f"{given} Hz leaves no range against the default {'--fmax' if args.fmax is None else '--fmin'} "
            f"{high if args.fmax is None else low:g} Hz (around f_n = {fn:.0f} Hz); give both"
        )
    if (args.fmin is not None or args.fmax is not None) and misses_resonance(fmin, fmax, fn):
        warnings.warn(
            f"the sweep {fmin:g}-{fmax:g} Hz misses f_n/4 .. 1.2 f_n = {fn / 4:.0f}-{1.2 * fn:.0f} Hz "
            f"(f_n = {fn:.0f} Hz at {torque:g} N.m): no resonance in range; leave out --fmin/--fmax "
            f"for {low:g}-{high:g} Hz",
            stacklevel=1,
        )
    return fmin, fmax


def _check_frequencies(args) -> None:
    """--fmin and --fmax, where given, are finite mesh frequencies > 0 Hz."""
    for name, value in (("--fmin", args.fmin), ("--fmax", args.fmax)):
        if value is not None and not (math.isfinite(value) and value > 0.0):
            raise UsageError(f"{name} must be a finite mesh frequency > 0 Hz (got {value:g})")


def cmd_sweep(args) -> int:
    from gear_fmu.analysis.sweep import SweepSettings, run_sweep, write_csv
    from gear_fmu.fmu_info import tables_from_fmu

    # the other settings are checked before the FMU is built; the range may follow from its f_n
    _check_frequencies(args)
    given = args.fmin is not None and args.fmax is not None
    provisional = (args.fmin, args.fmax) if given else (1.0, 2.0)
    settings = SweepSettings(
        fmin=provisional[0],
        fmax=provisional[1],
        steps=args.steps,
        direction=args.direction,
        transient_cycles=args.transient_cycles,
        recorded_cycles=args.recorded_cycles,
        samples_per_cycle=args.samples_per_cycle,
    )
    csv_path, plot_path = _output_file(args.csv, "--csv"), _output_file(args.plot, "--plot")
    fmu, torque, parameters = _sweep_source(args)
    fmin, fmax = _sweep_range(args, tables_from_fmu(fmu), torque)
    settings = dataclasses.replace(settings, fmin=fmin, fmax=fmax)
    result = run_sweep(
        fmu,
        torque,
        settings,
        via=args.via,
        etc=not args.no_etc,
        parameters=parameters,
        progress=sys.stderr.isatty() and not args.json,
    )
    if csv_path:
        write_csv(result.rows(), csv_path)
    if plot_path:
        from gear_fmu.plots import plot_sweep

        plot_sweep(result, plot_path)
    if args.json:
        print(json.dumps(result.to_dict()))
        return 0
    print(
        f"{result.pair} at T = {result.torque:g} N.m, ETC {'on' if result.etc else 'off'}, via {result.via}: "
        f"f_n = {result.natural_frequency:.0f} Hz, {settings.steps} steps {settings.fmin:g}-{settings.fmax:g} Hz"
    )
    for b in result.branches():
        i = int(b.arms.argmax())
        found = result.jumps(b.direction)
        jumps = f"jumps at {', '.join(f'{f:.0f}' for f in found)} Hz" if found else "no jump"
        print(
            f"  {b.direction:4s}: peak A_rms {b.arms[i] * 1e6:.2f} um at {b.mesh_frequency[i]:.0f} Hz; {jumps}; "
            f"teeth apart at {int(b.separation.sum())} steps, back-flank contact at {int(b.back_contact.sum())}"
        )
    print(f"  sweep took {result.elapsed_seconds:.2f} s (FMU {fmu})")
    for label, path in (("csv", csv_path), ("plot", plot_path)):
        if path:
            print(f"  {label}: {path}")
    return 0


def cmd_response(args) -> int:
    from gear_fmu.analysis.response import ResponseSettings, frequency_response
    from gear_fmu.fmu_info import tables_from_fmu

    _check_frequencies(args)
    if args.fmin is not None and args.fmax is not None and not args.fmin < args.fmax:
        raise UsageError(f"--fmin must be below --fmax (got {args.fmin:g}, {args.fmax:g} Hz)")
    settings = ResponseSettings(
        cycles=args.cycles,
        samples_per_cycle=args.samples_per_cycle,
        contact_samples_per_cycle=args.contact_samples_per_cycle,
        max_step=args.max_step,
        step=min(ResponseSettings.step, args.max_step),
    )
    plot_path = _output_file(args.plot, "--plot")
    fmu, torque, parameters = _sweep_source(args)
    fmin, fmax = _sweep_range(args, tables_from_fmu(fmu), torque)
    settings = dataclasses.replace(settings, fmin=fmin, fmax=fmax)
    result = frequency_response(fmu, torque, settings, via=args.via, etc=not args.no_etc, parameters=parameters)
    doubled = []
    if args.doubled:
        from gear_fmu.analysis.response import doubled_branch

        for point in result.special_points:
            if point.kind == "period-doubling":
                doubled.append(
                    doubled_branch(fmu, torque, result, point, via=args.via, etc=not args.no_etc, parameters=parameters)
                )
    sweep = None
    if plot_path:
        from gear_fmu.plots import plot_response

        if not args.no_sweep:
            from gear_fmu.analysis.sweep import SweepSettings, run_sweep

            sweep = run_sweep(
                fmu,
                torque,
                SweepSettings(fmin=fmin, fmax=fmax),
                via=args.via,
                etc=not args.no_etc,
                parameters=parameters,
            )
        plot_response(result, plot_path, sweep, doubled=doubled)
    if args.json:
        print(json.dumps({**result.to_dict(), **({"doubled": [d.to_dict() for d in doubled]} if args.doubled else {})}))
        return 0
    print(
        f"{result.pair} at T = {result.torque:g} N.m, ETC {'on' if result.etc else 'off'}, via {result.via}: "
        f"f_n = {result.natural_frequency:.0f} Hz, {len(result.orbits)} periodic orbits {fmin:g}-{fmax:g} Hz "
        f"({result.stopped})"
    )
    for branch in result.branches():
        orbits = branch["orbits"]
        peak = max(orbits, key=lambda o: o.arms)
        print(
            f"  {'stable  ' if branch['stable'] else 'unstable'} {orbits[0].mesh_frequency:7.1f} -> "
            f"{orbits[-1].mesh_frequency:7.1f} Hz: peak A_rms {peak.arms * 1e6:.2f} um at {peak.mesh_frequency:.0f} Hz"
        )
    for point in result.special_points:
        print(f"  {point.kind} at {point.mesh_frequency:.1f} Hz, A_rms {point.arms * 1e6:.2f} um")
    for d in doubled:
        start = d.orbits[0]
        print(
            f"  period-doubled branch from {start.mesh_frequency:.1f} Hz: {len(d.orbits)} orbits, largest f_m/2 "
            f"amplitude {max(o.subharmonic for o in d.orbits) * 1e6:.3g} um; {d.stopped}"
        )
    if args.doubled and not doubled:
        print("  no period doubling in range: no doubled branch to follow")
    print(f"  continuation took {result.elapsed_seconds:.2f} s, {result.integrated_cycles} mesh cycles integrated")
    if plot_path:
        print(f"  plot: {plot_path}")
    return 0
