"""The commands on a pair: pairs, stiffness and geometry."""

from __future__ import annotations

import dataclasses
import json
import math
import time
import warnings

from gear_fmu.cli.options import PAIR_SET_HELP, UsageError, _output_file, _pair_source, _set_option, _torque_option


def add_commands(sub) -> None:
    """The parsers of pairs, stiffness and geometry."""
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
    print(
        f"{f'  with {len(result.harmonic_amplitude)} harmonics':26s}{result.ste_peak_to_peak_truncated * 1e6:.4f} um "
        "(what an FMU with harmonics = N shows: its series round the waveform's corners)"
    )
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
