"""The ``gear-fmu`` command line. JSON output is a stable contract; SI units throughout."""

from __future__ import annotations

import argparse
import json
import sys
import time

__all__ = ["main"]


def _add_pair_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--torque", type=float, default=170.0, help="pinion torque T [N.m] (default 170)")
    p.add_argument("--no-etc", action="store_true", help="ignore the extended tooth contact (theoretical intervals)")
    p.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        default=[],
        help="override a field of the pair, e.g. bore_radius=0.03 (both bodies) or pinion.addendum=0.9",
    )


def _model_options(args):
    from model import ModelOptions

    return ModelOptions(
        etc=not args.no_etc,
        foundation=getattr(args, "foundation", "series"),
        hertz=getattr(args, "hertz", "load"),
        stiffness_definition=getattr(args, "definition", "paper"),
    )


def _load(args):
    from model import load_pair
    from model.pair import parse_overrides

    return load_pair(args.pair, parse_overrides(args.set))


def cmd_pairs(args) -> int:
    from model import builtin_pairs, load_pair, mesh_geometry

    rows = []
    for name, desc in builtin_pairs().items():
        pair = load_pair(name)
        mesh = mesh_geometry(pair)
        rows.append({"name": name, "involute_contact_ratio": mesh.contact_ratio, "description": desc})
    if args.json:
        print(json.dumps(rows, indent=2))
    else:
        for r in rows:
            print(f"{r['name']:8s} ICR {r['involute_contact_ratio']:.3f}  {r['description']}")
    return 0


def cmd_stiffness(args) -> int:
    import dataclasses

    from model import build_model, mesh_stiffness

    pair = _load(args)
    options = _model_options(args)
    started = time.perf_counter()
    model = build_model(pair, options)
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
    if args.json:
        print(json.dumps(result.to_dict()))
    else:
        print(f"pair                      {result.pair}")
        print(f"torque                    {result.torque:g} N.m")
        print(f"extended tooth contact    {'on' if result.etc else 'off'}")
        print(f"foundation / plane        {result.foundation} / plane {result.plane}")
        print(f"involute contact ratio    {result.involute_contact_ratio:.4f}")
        print(f"extended contact ratio    {result.extended_contact_ratio:.4f}")
        print(f"mean mesh stiffness K0    {result.mean_stiffness:.5e} N/m")
        for n, (a, ph) in enumerate(zip(result.harmonic_amplitude, result.harmonic_phase), start=1):
            print(f"  K{n} / psi{n}               {a:.4e} N/m  {ph:+.4f} rad")
        print(f"equivalent mass m_e       {result.equivalent_mass:.5f} kg")
        print(f"natural frequency f_n     {result.natural_frequency:.1f} Hz")
        print(f"computed in               {elapsed * 1e3:.1f} ms")
        if args.plot:
            print(f"plot                      {args.plot}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="gear-fmu",
        description="Spur-gear mesh stiffness with extended tooth contact (Zheng et al. 2022) and its FMI co-simulation FMU.",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("pairs", help="list the built-in gear pairs")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_pairs)

    p = sub.add_parser("stiffness", help="mesh stiffness, load sharing and contact ratios of a pair")
    p.add_argument("pair", help="built-in pair name (see 'gear-fmu pairs') or path to a TOML file")
    _add_pair_options(p)
    p.add_argument("--points", type=int, default=100, help="mesh positions P per cycle (default 100)")
    p.add_argument("--harmonics", type=int, default=4, help="Fourier harmonics N (default 4)")
    p.add_argument("--foundation", choices=["series", "sainsot"], default="series", help="fillet-foundation model")
    p.add_argument("--hertz", choices=["load", "constant"], default="load", help="Hertz contact law")
    p.add_argument(
        "--definition",
        choices=["paper", "transmission_error"],
        default="paper",
        help="mesh stiffness as sum F_j/delta_j (Eq. 3.1) or load / loaded transmission error",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object (SI units)")
    p.add_argument("--plot", metavar="FILE.png", help="draw the waveform with and without ETC and the load shares")
    p.set_defaults(func=cmd_stiffness)

    from . import build

    p = sub.add_parser("build", help="build the gear-mesh FMU of a pair (same as build_fmu.py)")
    build.add_arguments(p)
    p.set_defaults(func=build.run)

    from . import commands

    p = sub.add_parser("sweep", help="stepped frequency sweep of the FMU (up, down or both) with fmpy")
    commands.add_sweep_arguments(p)
    p.set_defaults(func=commands.run_sweep_command)
    return parser


def main(argv: list[str] | None = None) -> int:
    from model import PairError, TripleContactError

    from .native_export import NativeBuildError

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (PairError, TripleContactError, ValueError, FileNotFoundError, KeyError, NativeBuildError) as exc:
        print(f"gear-fmu: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
