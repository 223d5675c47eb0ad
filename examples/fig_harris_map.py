"""Harris map of B-1.75: the peak-to-peak loaded static transmission error against torque, for
several amounts of long linear tip relief on both bodies (from the highest point of single-tooth
contact to the tip).

Without relief the STE fluctuation grows with the load. A tip relief of amount C removes it near
the torque at which the single-pair deflection equals C, so the minimum of each curve moves to
higher torque as C grows: designers pick C for the design load. Above 273 N.m a third pair enters.

The relieved gaps are where the modified flanks really touch (model.flank_contact, the default);
the thin dashed curves take the reliefs at the involutes' conjugate point instead (the first-order
rule of earlier versions), and the printout compares the minima of both.
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from _common import output_path
from model import ModelOptions, build_model, load_pair, mesh_stiffness
from model.modification import highest_single_contact_diameters
from model.plots import save

AMOUNTS_UM = (0.0, 3.0, 6.0, 9.0, 12.0)


def main(argv=None):
    path = output_path(__doc__, "fig_harris_map.png", argv)
    base = build_model(load_pair("B-1.75"))
    dp, dg = highest_single_contact_diameters(base.mesh)
    torques = np.linspace(10.0, 400.0, 40)
    fig, (ax, ax_w) = plt.subplots(1, 2, figsize=(13, 4.8))
    for amount in AMOUNTS_UM:
        over = {}
        if amount > 0:
            over = {"pinion.tip_relief": amount * 1e-6, "pinion.tip_relief_start_diameter": dp,
                    "gear.tip_relief": amount * 1e-6, "gear.tip_relief_start_diameter": dg}
        model = build_model(load_pair("B-1.75", over))
        ptp = np.array([mesh_stiffness(model, float(t)).ste_peak_to_peak for t in torques])
        line, = ax.plot(torques, ptp * 1e6, label=f"C_a = {amount:g} µm" if amount else "no relief")
        if amount:
            best = torques[np.argmin(ptp)]
            ax.plot(best, ptp.min() * 1e6, "v", color=line.get_color())
            rule = build_model(load_pair("B-1.75", over), ModelOptions(relief_contact="conjugate"))
            before = np.array([mesh_stiffness(rule, float(t)).ste_peak_to_peak for t in torques])
            ax.plot(torques, before * 1e6, "--", lw=0.8, color=line.get_color())
            print(f"C_a = {amount:g} um: smallest STE p-p {ptp.min() * 1e6:.3f} um at {best:.0f} N.m "
                  f"(conjugate-point rule: {before.min() * 1e6:.3f} um at {torques[np.argmin(before)]:.0f} N.m; "
                  f"largest difference {np.max(np.abs(ptp - before)) * 1e6:.3f} um)")
        if amount in (0.0, 6.0):
            r = mesh_stiffness(model, 200.0)
            ax_w.plot(r.mesh_position * 180 / np.pi, r.static_transmission_error * 1e6, color=line.get_color(),
                      label=f"{'no relief' if not amount else f'C_a = {amount:g} µm'}, 200 N.m")
    ax.set_xlabel("pinion torque T [N.m]")
    ax.set_ylabel("loaded STE peak-to-peak [µm]")
    ax.set_title(f"B-1.75, long linear tip relief from d = {dp * 1e3:.2f} mm (HPSTC) on both bodies\n"
                 "(dashed: reliefs taken at the conjugate point)", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax_w.set_xlabel("mesh position alpha [deg]")
    ax_w.set_ylabel("loaded static transmission error [µm]")
    ax_w.set_title("STE over one mesh cycle")
    ax_w.legend(fontsize=8)
    ax_w.grid(alpha=0.3)
    save(fig, path)
    print(path)


if __name__ == "__main__":
    sys.exit(main())
