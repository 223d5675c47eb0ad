"""Stepped sweeps of B-1.37 and B-1.77 at 170 N.m, up and down, through the FMU with fmpy (Fig. 5.6)."""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from _common import output_path
from gear_fmu.export.cache import cached_fmu
from gear_fmu.plots import mark_resonances
from gear_fmu.analysis.sweep import SweepSettings, run_sweep
from model import load_pair
from model.plots import save

PAPER_FN = {"B-1.37": 2740.0, "B-1.77": 2900.0}


def main(argv=None):
    path = output_path(__doc__, "fig_5_6_sweeps.png", argv)
    settings = SweepSettings()
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.6))
    for ax, name in zip(axes, ("B-1.37", "B-1.77")):
        res = run_sweep(cached_fmu(load_pair(name)), 170.0, settings, via="fmu")
        ax.plot(res.up.mesh_frequency, res.up.arms * 1e6, ".-", ms=3, lw=0.7, label="stepping up")
        ax.plot(res.down.mesh_frequency, res.down.arms * 1e6, "o", mfc="none", ms=3, label="stepping down")
        mark_resonances(ax, res.natural_frequency, settings.fmin, settings.fmax)
        ax.axvline(PAPER_FN[name], color="C3", lw=0.8, ls="--", label=f"paper f_n = {PAPER_FN[name]:.0f} Hz")
        ax.set_title(f"{name}, T = 170 N.m, f_n = {res.natural_frequency:.0f} Hz (ours)")
        ax.set_xlabel("mesh frequency [Hz]")
        ax.set_ylabel("A_rms [µm]")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        print(f"{name}: sweep via fmpy took {res.elapsed_seconds:.1f} s")
    save(fig, path)
    print(path)


if __name__ == "__main__":
    sys.exit(main())
