"""B-1.37 at 170 N.m with three stiffness models: polynomial foundation, ring series without and with ETC (Fig. 5.8)."""

import sys
import uuid
import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from _common import output_path
from gear_fmu.export.build import fmu_tables
from gear_fmu.plots import mark_resonances
from gear_fmu.analysis.sweep import SweepSettings, run_sweep
from model import load_pair
from model.plots import save


def main(argv=None):
    path = output_path(__doc__, "fig_5_8_foundations.png", argv)
    pair = load_pair("B-1.37")
    settings = SweepSettings()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # h = 3.2 is inside Sainsot's bounds; plane stress is not, on purpose
        poly = fmu_tables(pair, foundation="sainsot")
    series = fmu_tables(pair)
    for t in (poly, series):
        t.update(model_name="GearMeshSlave", guid=str(uuid.uuid4()))
    cases = [(poly, False, "polynomial foundation (Sainsot), no ETC"), (series, False, "ring series, no ETC"), (series, True, "ring series, with ETC")]
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.6))
    for k, (tables, etc, label) in enumerate(cases):
        res = run_sweep(tables, 170.0, settings, via="direct", etc=etc)
        for ax in axes:
            ax.plot(res.up.mesh_frequency, res.up.arms * 1e6, ".-", color=f"C{k}", ms=2, lw=0.7, label=f"{label}, up (f_n {res.natural_frequency:.0f} Hz)")
            ax.plot(res.down.mesh_frequency, res.down.arms * 1e6, "o", color=f"C{k}", mfc="none", ms=2.5, label=f"{label}, down")
        mark_resonances(axes[1], res.natural_frequency, 500, 1700) if etc else None
    axes[1].set_xlim(500, 1700)
    axes[1].set_ylim(0, 8)
    axes[0].set_title("overview")
    axes[1].set_title("super-harmonic region (enlarged)")
    for ax in axes:
        ax.set_xlabel("mesh frequency [Hz]")
        ax.set_ylabel("A_rms [µm]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=6)
    save(fig, path)
    print(path)


if __name__ == "__main__":
    sys.exit(main())
