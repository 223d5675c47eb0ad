"""Steady phase portraits q-q' at f_n, f_n/2, f_n/3 and f_n/4 on the stepped-up branch, with and without ETC (Fig. 6.10)."""

import sys
import uuid

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from _common import output_path
from gear_fmu.export.build import fmu_tables
from gear_fmu.analysis.sweep import SweepSettings, steady_orbit
from model import load_pair, mesh_stiffness
from model.plots import save


def main(argv=None):
    path = output_path(__doc__, "fig_6_10_portraits.png", argv)
    pair = load_pair("B-1.37")
    tables = fmu_tables(pair)
    tables.update(model_name="GearMeshSlave", guid=str(uuid.uuid4()))
    settings = SweepSettings(fmin=500.0, fmax=3500.0, steps=601)
    fig, axes = plt.subplots(1, 4, figsize=(17, 4.2))
    for torque, color in ((60.0, "C0"), (120.0, "C1"), (200.0, "C2")):
        for etc, style in ((True, "-"), (False, "--")):
            fn = mesh_stiffness(pair, torque).natural_frequency  # with ETC, for both cases
            targets = [fn / k for k in (1, 2, 3, 4)]
            orbits = steady_orbit(tables, torque, targets, settings, etc=etc, cycles=2, samples_per_cycle=256)
            for ax, k, orbit in zip(axes, (4, 3, 2, 1), orbits):  # sorted ascending: f_n/4 first
                ax.plot(orbit[:, 0] * 1e6, orbit[:, 1], style, color=color, lw=1.0 if etc else 0.8, alpha=1.0 if etc else 0.7,
                        label=f"T = {torque:g} N.m, ETC {'on' if etc else 'off'}")
    for ax, label in zip(axes, ("f_n/4", "f_n/3", "f_n/2", "f_n")):
        ax.set_title(f"f_m = {label} (f_n of the ETC stiffness)")
        ax.set_xlabel("q [µm]")
        ax.set_ylabel("dq/dt [m/s]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=6)
    save(fig, path)
    print(path)


if __name__ == "__main__":
    sys.exit(main())
