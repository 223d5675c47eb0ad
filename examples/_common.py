"""Shared command-line handling of the example scripts (each writes one PNG)."""

import argparse
from dataclasses import dataclass
from pathlib import Path

REFERENCE_PAIR = "B-1.37"  # the pair the figures were drawn for; its torques and frequencies are the scale


def output_path(description: str, default_name: str, argv=None) -> Path:
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("-o", "--output", default=str(Path("out") / default_name), help=f"PNG to write (default out/{default_name})")
    return Path(ap.parse_args(argv).output)


@dataclass(frozen=True)
class PairChoice:
    """The pair an example runs, and how its figure's B-1.37 torques and frequencies carry over.

    ``torque_scale`` is the pair's nominal torque (the FMU's default, as ``gear-fmu sweep`` takes it)
    over B-1.37's 170 N.m, ``frequency_scale`` its f_n there over B-1.37's: both exactly 1 for
    B-1.37, so the figures drawn for it are unchanged."""

    name: str  # a built-in pair's name or a pair file, as given
    label: str  # the pair's own name
    torque_scale: float
    frequency_scale: float
    nominal_torque: float  # [N m]
    natural_frequency: float  # f_n at the nominal torque [Hz]

    def torque(self, reference: float) -> float:
        """A figure's B-1.37 torque [N m] for this pair, rounded to 3 significant digits."""
        return float(f"{reference * self.torque_scale:.3g}")

    def frequency(self, reference: float) -> float:
        """A figure's B-1.37 frequency [Hz] for this pair, rounded to 3 significant digits."""
        return float(f"{reference * self.frequency_scale:.3g}")


def _nominal(name: str) -> tuple[str, float, float]:
    from gear_fmu.analysis.sweep import table_natural_frequency
    from gear_fmu.export.build import fmu_tables
    from model import load_pair

    pair = load_pair(name)
    tables = fmu_tables(pair)
    torque = float(tables["nominal_torque"])
    return pair.name, torque, table_natural_frequency(tables, torque)


def pair_and_output(description: str, default_name: str, argv=None, extra=None):
    """(PairChoice, PNG path, the parsed arguments) from ``--pair`` (default B-1.37: a built-in
    pair's name or a pair file) and ``-o``; ``extra(parser)`` adds an example's own options. A pair
    that does not load is one line on stderr and exit status 2."""
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("-o", "--output", default=str(Path("out") / default_name), help=f"PNG to write (default out/{default_name})")
    ap.add_argument("--pair", default=REFERENCE_PAIR,
                    help="a built-in pair's name or a pair file (TOML); the figure's torques and frequencies "
                         f"scale with its nominal torque and natural frequency (default {REFERENCE_PAIR})")
    if extra is not None:
        extra(ap)
    args = ap.parse_args(argv)
    try:
        label, torque, fn = _nominal(args.pair)
    except (OSError, ValueError) as exc:  # a missing or invalid pair file, an impossible geometry
        ap.error(f"--pair {args.pair}: {exc}")
    _, ref_torque, ref_fn = _nominal(REFERENCE_PAIR) if args.pair != REFERENCE_PAIR else (label, torque, fn)
    choice = PairChoice(args.pair, label, torque / ref_torque, fn / ref_fn, torque, fn)
    return choice, Path(args.output), args
