"""The commands that make or read FMUs and archives: build, info, ssp and cache."""

from __future__ import annotations

import json

from gear_fmu.cli.options import UsageError, _add_build_arguments, _output_file, _pair_source


def add_build_command(sub) -> None:
    """The parser of build."""
    p = sub.add_parser("build", help="build the gear-mesh FMU of a pair (same as build_fmu.py)")
    _add_build_arguments(p)
    p.set_defaults(func=cmd_build)


def add_tool_commands(sub) -> None:
    """The parsers of info, ssp and cache."""
    from gear_fmu.export.cache import cache_dir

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
    p.add_argument(
        "--pair",
        help="the drivetrain's mesh, or the reducer's first stage: a built-in pair or a TOML file "
        "(default reducer-25-50); its table covers 1.25 times the motor's stall torque",
    )
    p.add_argument("--pair2", help="two-stage only: the second stage (default hcr-40-60)")
    p.set_defaults(func=cmd_ssp)

    p = sub.add_parser("cache", help=f"list or clear the FMU cache (now {cache_dir()}; set GEAR_FMU_CACHE to move it)")
    p.add_argument("action", choices=["list", "clear"])
    p.set_defaults(func=cmd_cache)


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
    if args.ports == "coupling" and args.no_kernel_library:  # (build_fmu refuses --fmi 3 and --source-only)
        raise UsageError("--ports coupling runs no integrator kernel: leave out --no-kernel-library")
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
        ports=args.ports,
    )
    what = "sources only, no binary" if args.source_only else f"runtime {spec.runtime}"
    if spec.platforms:
        what += ", " + " ".join(spec.platforms)
    if spec.runtime == "python" and args.ports == "torque":
        what += ", kernel compiled in" if spec.kernel_library else ", numba kernel"
    lo, hi = spec.tables["torque"][0], spec.tables["torque"][-1]
    if args.ports == "coupling":
        what += ", coupling layout: pinion_speed, gear_speed and load_torque in, pinion_torque and gear_torque out"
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
    binaries = ", ".join(info["binaries"]) or "none (sources only)"
    if info["runtime"] == "python" and info["binaries"] and info["ports"] == "coupling":
        binaries += " (PythonFMU)"
    elif info["runtime"] == "python" and info["binaries"]:
        kernels = ", ".join(info["kernel_platforms"])
        binaries += (
            f" (PythonFMU; its kernel compiled for {kernels}, elsewhere kernel.py with numba or interpreted)"
            if kernels
            else " (PythonFMU; its kernel is kernel.py, with numba or interpreted)"
        )
    print(f"  binaries: {binaries}")
    order = info["input_derivative_order"]
    smooth = f", with input derivatives up to order {order}" if info["input_derivatives"] and order else ""
    print(f"  interfaces: {' and '.join(info['interfaces'])}{smooth}")
    print(
        f"  stiffness table |T| {lo:g}..{hi:g} N.m ({info['torque_points']} points); teeth {info['teeth'][0]}/"
        f"{info['teeth'][1]}; equivalent mass {info['equivalent_mass']:.5g} kg"
    )
    if info["ports"] == "coupling":
        print("  layout: coupling (both shaft speeds in, both mesh torques out; the shafts own the inertias)")
    if info["hunting_cycles"] > 1:
        print(f"  hunting period: {info['hunting_cycles']} mesh cycles (per-tooth deviations, run-out, spall or crack)")
    _print_variables(info)
    return 0


def _print_variables(info: dict) -> None:
    """The variables by group, in columns as wide as their longest entry."""
    rows = {
        group: [
            (
                v["name"],
                v["type"],
                v["unit"] or "-",
                _fmt(v["start"]),
                f"[{_fmt(v['min'])}, {_fmt(v['max'])}]" if v["min"] is not None or v["max"] is not None else "",
                v["description"] or "",
            )
            for v in info[group]
        ]
        for group in ("parameters", "inputs", "outputs", "constants")
    }
    every = [row for group in rows.values() for row in group]
    widths = [max((len(row[i]) for row in every), default=0) for i in range(5)]
    for group, entries in rows.items():
        if not entries:
            continue
        print(f"  {group}:")
        for name, kind, unit, start, bounds, text in entries:
            print(
                f"    {name:{widths[0]}s}  {kind:{widths[1]}s}  {unit:{widths[2]}s}  start {start:{widths[3]}s}  "
                f"{bounds:{widths[4]}s}  {text}".rstrip()
            )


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
    if args.pair2 and args.system != "two-stage":
        raise UsageError("--pair2 is the two-stage reducer's second stage; the drivetrain takes --pair")
    pair, pair2 = (_pair_source(p, "ssp") if p else None for p in (args.pair, args.pair2))
    system = system_by_name(args.system, args.runtime, pair, pair2)
    path = write_ssp(system, output, stop, step)
    around = f", around {' and '.join(p for p in (pair, pair2) if p)}" if pair or pair2 else ""
    print(
        f"wrote {path} (system {args.system}{around}, mesh runtime {args.runtime}; run it with a {step:g} s step, "
        f"default experiment 0-{stop:g} s)"
    )
    return 0
