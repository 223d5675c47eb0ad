"""The ``gear-fmu`` command line: it parses, checks and dispatches; the work lives in the library.

JSON output is a stable contract in SI units. Every bad input gets one line on stderr,
``gear-fmu: error: ...``, and exit status 2, before any long computation where it can be checked
up front; a warning is one line, ``gear-fmu: warning: ...``. No traceback is ever shown.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import sys
import time
import warnings
from pathlib import Path
from typing import NoReturn

__all__ = ["main", "build_parser", "build_script_main"]

DEFAULT_TORQUE = 170.0


class UsageError(ValueError):
    """A command-line value that cannot work; the message says which and why."""


# ------------------------------------------------------------------ shared options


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


# ------------------------------------------------------------------ checks made before any work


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


# ------------------------------------------------------------------ commands


def cmd_pairs(args) -> int:
    from model import builtin_pairs, load_pair, mesh_geometry

    rows: list[dict] = []
    for name, desc in builtin_pairs().items():
        mesh = mesh_geometry(load_pair(name))
        rows.append({"name": name, "involute_contact_ratio": mesh.contact_ratio, "description": desc})
    if args.json:
        print(json.dumps(rows, indent=2))
    else:
        width = max(len(r["name"]) for r in rows)
        for r in rows:
            print(f"{r['name']:{width}s}  ICR {r['involute_contact_ratio']:.3f}  {r['description']}")
    return 0


def cmd_stiffness(args) -> int:
    import dataclasses

    from model import ModelOptions, build_model, load_pair, mesh_stiffness
    from model.pairfile import parse_overrides

    _output_file(args.plot, "--plot")
    pair = load_pair(_pair_source(args.pair, "stiffness"), parse_overrides(args.set))
    options = ModelOptions(
        etc=not args.no_etc,
        foundation=args.foundation,
        hertz=args.hertz,
        stiffness_definition=args.definition,
        relief_contact=args.relief_contact,
    )
    started = time.perf_counter()
    model = build_model(pair, options)
    if args.period == "hunting":
        return _hunting(model, args, started)
    if pair.pinion.deviates or pair.gear.deviates:
        warnings.warn(
            "the one-cycle results describe the nominal teeth; --period hunting includes the flank "
            "and profile deviations, the run-out, the spalls and the cracks",
            stacklevel=1,
        )
    result = mesh_stiffness(model, args.torque, points=args.points, harmonics=args.harmonics)
    elapsed = time.perf_counter() - started
    result = dataclasses.replace(result, elapsed_seconds=elapsed)
    if args.plot:
        from model.plots import plot_stiffness

        other = mesh_stiffness(
            build_model(pair, dataclasses.replace(options, etc=not options.etc)),
            args.torque,
            points=args.points,
            harmonics=args.harmonics,
        )
        with_etc, without = (result, other) if options.etc else (other, result)
        plot_stiffness(with_etc, without, args.plot)
    terms = None
    if args.terms:
        from model.terms import compliance_terms

        terms = compliance_terms(model, max(args.torque, 1e-9), points=args.points)
    if args.json:
        out = result.to_dict()
        if terms is not None:
            out["terms"] = terms.to_dict()
        print(json.dumps(out))
        return 0
    print(f"pair                      {result.pair}")
    print(f"torque                    {result.torque:g} N.m")
    print(f"extended tooth contact    {'on' if result.etc else 'off'}")
    print(f"foundation / plane        {result.foundation} / plane {result.plane}")
    print(f"involute contact ratio    {result.involute_contact_ratio:.4f}")
    print(f"extended contact ratio    {result.extended_contact_ratio:.4f}")
    print(
        f"loaded pairs              {result.max_pairs_in_contact} at most (tooth offsets {list(result.tooth_offset)})"
    )
    print(f"loaded STE peak-to-peak   {result.ste_peak_to_peak * 1e6:.4f} um")
    print(f"mean mesh stiffness K0    {result.mean_stiffness:.5e} N/m")
    for n, (a, ph) in enumerate(zip(result.harmonic_amplitude, result.harmonic_phase), start=1):
        print(f"  K{n} / psi{n}               {a:.4e} N/m  {ph:+.4f} rad")
    print(f"equivalent mass m_e       {result.equivalent_mass:.5f} kg")
    print(f"natural frequency f_n     {result.natural_frequency:.1f} Hz")
    print(f"computed in               {elapsed * 1e3:.1f} ms")
    if terms is not None:
        _print_terms(terms)
    if args.plot:
        print(f"plot                      {args.plot}")
    return 0


def _print_terms(terms) -> None:
    """The parts' shares of the mesh compliance and their compliances at the pitch point (pair 1)."""
    import numpy as np

    from model.terms import PARTS

    print("compliance by part         share of the strain energy; pair 1 at the cycle's start (pitch point) [m/N]")
    first = terms.tooth_offset.index(0) if 0 in terms.tooth_offset else 0
    for part in PARTS:
        value = terms.parts[part][0, first]
        at_pitch = f"{value:.4e}" if np.isfinite(value) else "-"
        print(f"  {part:22s}  {100 * terms.share[part]:5.1f} %   {at_pitch}")
    print(
        f"  the bodies (foundation)  {100 * terms.body_share:5.1f} %   "
        "(--foundation rigid leaves them out: the teeth-only stiffness)"
    )


def cmd_geometry(args) -> int:
    import math

    from model import load_pair
    from model.outline import dimensions
    from model.pairfile import parse_overrides

    _output_file(args.plot, "--plot")
    pair = load_pair(_pair_source(args.pair, "geometry"), parse_overrides(args.set))
    dims = dimensions(pair)
    alpha = None if args.position is None else math.radians(args.position)
    if args.plot:
        from model.plots import plot_geometry

        plot_geometry(pair, alpha, args.plot)
    if args.json:
        print(json.dumps(dims))
        return 0
    mm = 1e3
    print(f"pair                           {dims['pair']}")
    print(f"module / pressure angle        {dims['module'] * mm:g} mm / {dims['pressure_angle_deg']:g} deg")
    print(f"centre distance a              {dims['centre_distance'] * mm:.6f} mm")
    print(
        f"  reference a_0 / zero-backlash {dims['reference_centre_distance'] * mm:.6f} / {dims['zero_backlash_centre_distance'] * mm:.6f} mm"
    )
    print(f"working pressure angle alpha_w {dims['working_pressure_angle_deg']:.6f} deg")
    print(f"transverse contact ratio       {dims['transverse_contact_ratio']:.5f}")
    print(f"normal backlash of the geometry {dims['normal_backlash_of_geometry'] * 1e6:.3f} um")
    print(f"half backlash b (dynamics)     {dims['half_backlash'] * 1e6:.3f} um, {dims['half_backlash_source']}")
    rows = [
        ("teeth z", "teeth", 1, "d"),
        ("profile shift x", "profile_shift", 1, "+.4f"),
        ("reference diameter d [mm]", "reference_diameter", mm, ".4f"),
        ("base diameter d_b [mm]", "base_diameter", mm, ".4f"),
        ("operating pitch d_w [mm]", "operating_pitch_diameter", mm, ".4f"),
        ("tip diameter d_a [mm]", "tip_diameter", mm, ".4f"),
        ("root diameter d_f [mm]", "root_diameter", mm, ".4f"),
        ("form diameter d_Ff [mm]", "form_diameter", mm, ".4f"),
        ("start of active profile [mm]", "active_profile_start_diameter", mm, ".4f"),
        ("thickness on d [mm]", "reference_thickness", mm, ".4f"),
        ("thickness on d_w [mm]", "operating_pitch_thickness", mm, ".4f"),
        ("tip thickness s_a [mm]", "tip_thickness", mm, ".4f"),
        ("tip clearance at root [mm]", "tip_clearance", mm, ".4f"),
        ("least shift, no undercut", "least_shift_without_undercut", 1, "+.4f"),
        ("bore radius R_int [mm]", "bore_radius", mm, ".3f"),
    ]
    print(f"{'':31s}{'pinion':>12s}{'gear':>12s}")
    for label, key, scale, fmt in rows:
        values = [dims[b][key] * scale if scale != 1 else dims[b][key] for b in ("pinion", "gear")]
        print(f"  {label:29s}" + "".join(f"{format(v, fmt):>12s}" for v in values))
    if args.plot:
        print(f"plot                           {args.plot}")
    return 0


def _hunting(model, args, started) -> int:
    """``gear-fmu stiffness --period hunting``: the loaded mesh over lcm(z_p, z_g) mesh cycles."""
    from model.hunting import hunting_period

    if args.torque <= 0:
        raise UsageError(f"--period hunting needs --torque > 0 N.m (got {args.torque:g})")
    result = hunting_period(model, args.torque, points=args.points)
    if result.unloaded_positions:
        raise UsageError(
            f"no tooth pair carries the load at {result.unloaded_positions} of the hunting period's "
            f"{result.pairs_in_contact.size} positions (without ETC a spall in single contact leaves none in its "
            "theoretical interval): the STE is undefined there; leave out --no-etc"
        )
    elapsed = time.perf_counter() - started
    if args.plot:
        from model.plots import plot_hunting

        plot_hunting(result, args.plot)
    if args.json:
        print(json.dumps(dict(result.to_dict(), elapsed_seconds=elapsed)))
        return 0
    _, amplitude = result.spectrum()
    z = result.teeth_gear
    revolutions = result.cycles // z  # lcm(z_p, z_g) is a multiple of z_g; order n is sample n * revolutions
    print(f"pair                      {result.pair}")
    print(f"torque                    {result.torque:g} N.m")
    print(f"hunting period            {result.cycles} mesh cycles, {revolutions} gear revolution(s)")
    print(f"loaded STE peak-to-peak   {result.ste_peak_to_peak * 1e6:.4f} um")
    print(f"STE at the mesh order {z:<3d} {amplitude[z * revolutions] * 1e6:.4f} um")
    shaft = [amplitude[n * revolutions] for n in range(1, 6)]
    print("shaft orders 1..5         " + " ".join(f"{v * 1e6:.4f}" for v in shaft) + " um")
    print(f"computed in               {elapsed * 1e3:.1f} ms")
    if args.plot:
        print(f"plot                      {args.plot}")
    return 0


def _table_range(torque_range, covering: float | None) -> tuple[float, float]:
    """The user's --torque-range, checked to hold ``covering`` (the default table is ``default_table``'s)."""
    lo, hi = (float(v) for v in torque_range)
    if covering is not None and not lo <= abs(covering) <= hi:
        raise UsageError(f"--torque {covering:g} N.m lies outside --torque-range {lo:g} {hi:g}; widen the range")
    return lo, hi


def cmd_build(args) -> int:
    from gear_fmu.export.build import build_fmu
    from model import load_pair
    from model.pairfile import parse_overrides

    output = _output_file(args.output, "-o")
    pair = load_pair(_pair_source(args.pair, "build"), parse_overrides(args.set))
    if args.no_kernel_library and args.runtime != "python":
        raise UsageError("--no-kernel-library applies to the python runtime only")
    if args.platforms is not None:
        from gear_fmu.export.platforms import parse_platforms, require_toolchains

        if args.source_only:
            raise UsageError("--source-only writes no binaries: leave out --platforms")
        if args.no_kernel_library:
            raise UsageError(
                "--platforms chooses the platforms of the kernel library: it cannot go with --no-kernel-library"
            )
        require_toolchains(parse_platforms(args.platforms, args.fmi))  # before the tables are computed
    from gear_fmu.export.build import DEFAULT_TORQUES, default_table

    table = default_table(pair) if args.torque_range is None else None
    torques = args.torques if args.torques is not None else table.torques if table else DEFAULT_TORQUES
    spec = build_fmu(
        pair,
        output,
        table.torque_range if table else _table_range(args.torque_range, None),
        torques,
        runtime=args.runtime,
        fmi_version=args.fmi,
        source_only=args.source_only,
        compiled_kernel=False if args.no_kernel_library else None,
        platforms=args.platforms,
    )
    what = "sources only, no binary" if args.source_only else f"runtime {spec.runtime}"
    if spec.platforms:
        what += ", " + " ".join(spec.platforms)
    if spec.runtime == "python":
        what += ", kernel compiled in" if spec.kernel_library else ", numba kernel"
    lo, hi = spec.tables["torque"][0], spec.tables["torque"][-1]
    hunting = spec.tables.get("hunting")
    if hunting:  # per-tooth deviations: the excitation repeats only over the hunting period
        what += f", hunting period of {hunting['cycles']} mesh cycles"
    print(
        f"built {spec.path} (FMI {spec.fmi_version}.0, {what}, model {spec.model_name}, torque table {lo:g}-{hi:g} N.m)"
    )
    if table:
        print(
            f"  torque table: the default, {len(spec.tables['torque'])} points up to {hi:g} N.m ({table.reason}); "
            "above it the top's stiffness holds, with a notice (--torque-range to choose)"
        )
    if spec.launcher:
        print(f"  {spec.launcher}")
    return 0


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
        jumps = f"jumps at {', '.join(f'{f:.0f}' for f in b.jumps)} Hz" if b.jumps else "no jump"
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


def _fmt(value) -> str:
    if value is None:
        return "-"
    try:
        return f"{float(value):g}"
    except (TypeError, ValueError):
        return str(value)


def cmd_info(args) -> int:
    from gear_fmu.fmu_info import describe_fmu

    info = describe_fmu(args.fmu)
    if args.json:
        print(json.dumps(info))
        return 0
    lo, hi = info["torque_range"]
    print(
        f"{args.fmu}: pair {info['pair']}, {info['runtime']} runtime, FMI {info['fmi_version']}, model {info['model_name']}"
    )
    print(f"  binaries: {', '.join(info['binaries']) or 'none (sources only)'}")
    smooth = ", with first-order input derivatives" if info["input_derivatives"] else ""
    print(f"  interfaces: {' and '.join(info['interfaces'])}{smooth}")
    print(
        f"  stiffness table |T| {lo:g}..{hi:g} N.m ({info['torque_points']} points); teeth {info['teeth'][0]}/"
        f"{info['teeth'][1]}; equivalent mass {info['equivalent_mass']:.5g} kg"
    )
    if info["hunting_cycles"] > 1:
        print(f"  hunting period: {info['hunting_cycles']} mesh cycles (per-tooth deviations, run-out, spall or crack)")
    for group in ("parameters", "inputs", "outputs"):
        print(f"  {group}:")
        for v in info[group]:
            rng = f"[{_fmt(v['min'])}, {_fmt(v['max'])}]" if v["min"] is not None or v["max"] is not None else ""
            print(
                f"    {v['name']:20s} {v['type']:8s} {v['unit'] or '-':6s} start {_fmt(v['start']):10s} {rng:22s} "
                f"{v['description'] or ''}"
            )
    return 0


def cmd_cache(args) -> int:
    from gear_fmu.export.cache import cache_dir, cache_entries, clear_cache

    if args.action == "list":
        entries = cache_entries()
        for e in entries:
            print(f"{e.size / 1e6:8.2f} MB  {e.path}")
        print(f"{len(entries)} FMU(s) in {cache_dir()}")
    else:
        print(f"removed {clear_cache()} file(s) from {cache_dir()}")
    return 0


def cmd_ssp(args) -> int:
    from gear_fmu.systems.library import DEFAULT_EXPERIMENTS, system_by_name
    from gear_fmu.systems.ssp import write_ssp

    output = _output_file(args.output, "-o")
    if output is None or output.suffix != ".ssp":
        raise UsageError(f"-o {output} must end in .ssp")
    stop, step = DEFAULT_EXPERIMENTS[args.system]
    path = write_ssp(system_by_name(args.system, args.runtime), output, stop, step)
    print(
        f"wrote {path} (system {args.system}, mesh runtime {args.runtime}; run it with a {step:g} s step, "
        f"default experiment 0-{stop:g} s)"
    )
    return 0


# ------------------------------------------------------------------ parser and entry point


class _Parser(argparse.ArgumentParser):
    """argparse with the project's one-line errors: ``gear-fmu: error: ...`` and a pointer to --help,
    instead of the whole usage (the subcommands' parsers are of this class too)."""

    def error(self, message: str) -> NoReturn:
        root = self.prog.split()[0]
        self.exit(2, f"{root}: error: {' '.join(message.split())} (see '{self.prog} --help')\n")


def build_parser(prog: str = "gear-fmu") -> argparse.ArgumentParser:
    from gear_fmu import __version__
    from gear_fmu.analysis.response import ResponseSettings
    from gear_fmu.analysis.sweep import SweepSettings
    from gear_fmu.export.cache import cache_dir

    parser = _Parser(
        prog=prog,
        description="Spur-gear mesh stiffness with extended tooth contact (Zheng et al. 2022) and its FMI co-simulation FMU.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("pairs", help="list the built-in gear pairs")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_pairs)

    p = sub.add_parser("stiffness", help="mesh stiffness, load sharing and contact ratios of a pair")
    p.add_argument("pair", help="built-in pair name (see 'gear-fmu pairs') or path to a TOML file")
    _torque_option(p, "pinion torque T [N.m] (default 170)")
    p.add_argument("--no-etc", action="store_true", help="ignore the extended tooth contact (theoretical intervals)")
    _set_option(p, PAIR_SET_HELP)
    p.add_argument("--points", type=int, default=100, help="mesh positions P per cycle (default 100)")
    p.add_argument("--harmonics", type=int, default=4, help="Fourier harmonics N (default 4)")
    p.add_argument(
        "--foundation",
        choices=["series", "sainsot", "rigid"],
        default="series",
        help="fillet-foundation model: the elastic ring (default), Sainsot's polynomial, or rigid: the teeth "
        "only, for a shaft or body model that already carries the gear body",
    )
    p.add_argument(
        "--terms",
        action="store_true",
        help="split the compliance into the beam, foundation (body) and contact parts of each loaded pair",
    )
    p.add_argument("--hertz", choices=["load", "constant"], default="load", help="Hertz contact law")
    p.add_argument(
        "--definition",
        choices=["paper", "transmission_error"],
        default="paper",
        help="mesh stiffness as sum F_j/delta_j (Eq. 3.1) or load / loaded transmission error",
    )
    p.add_argument(
        "--period",
        choices=["cycle", "hunting"],
        default="cycle",
        help="one mesh cycle of ideal teeth (default) or the hunting period lcm(z_p, z_g) with the "
        "pair's per-tooth flank deviations (or tolerance_class), profile deviations, runout, spall and root crack",
    )
    p.add_argument(
        "--relief-contact",
        choices=["exact", "conjugate"],
        default="exact",
        help="a relieved pair's gap where the modified profiles really touch (default) or the reliefs "
        "added at the involutes' conjugate point (the first-order rule, for comparison)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object (SI units)")
    p.add_argument("--plot", metavar="FILE.png", help="draw the waveform with and without ETC and the load shares")
    p.set_defaults(func=cmd_stiffness)

    p = sub.add_parser(
        "geometry", help="the derived dimensions of a pair (alpha_w, diameters, thicknesses, contact ratio, clearances)"
    )
    p.add_argument("pair", help="built-in pair name (see 'gear-fmu pairs') or path to a TOML file")
    _set_option(p, PAIR_SET_HELP)
    p.add_argument(
        "--position",
        type=float,
        metavar="DEG",
        help="mesh position alpha [deg] of the picture (action angle of pinion tooth 1; default: at the pitch point)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object (SI units, angles in degrees)")
    p.add_argument("--plot", metavar="FILE.png", help="draw both tooth profiles in mesh with their circles")
    p.set_defaults(func=cmd_geometry)

    p = sub.add_parser("build", help="build the gear-mesh FMU of a pair (same as build_fmu.py)")
    _add_build_arguments(p)
    p.set_defaults(func=cmd_build)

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

    p = sub.add_parser("info", help="what a built FMU is: pair, runtime, torque range, variables with units and ranges")
    p.add_argument("fmu", metavar="FILE.fmu")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_info)

    p = sub.add_parser(
        "ssp", help="write the drivetrain or the two-stage reducer as an SSP 1.0 archive (FMUs, structure, parameters)"
    )
    p.add_argument("system", choices=["drivetrain", "two-stage"])
    p.add_argument("-o", "--output", required=True, metavar="FILE.ssp", help="the archive to write")
    p.add_argument("--runtime", choices=["python", "native"], default="python", help="runtime of the mesh FMUs")
    p.set_defaults(func=cmd_ssp)

    p = sub.add_parser("cache", help=f"list or clear the FMU cache (now {cache_dir()}; set GEAR_FMU_CACHE to move it)")
    p.add_argument("action", choices=["list", "clear"])
    p.set_defaults(func=cmd_cache)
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


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
