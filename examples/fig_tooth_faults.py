"""The loaded STE and its order spectrum over one revolution of B-1.37 (50/50) at 170 N.m, for the
deviations a condition-monitoring user looks for: a pitch error on one pinion tooth, a run-out of
the pinion, a spall on one pinion tooth that grows along its flank, and a root crack on one pinion
tooth that grows in depth.

Each row: the STE over the gear's rotation (left) and its amplitude per order of the revolution
(right, the mesh order is 50). A pitch error is an impulse once per revolution, so every shaft
order and the sidebands 50 +- k light up; a run-out is one sinusoid of amplitude F_r / 2 at order 1
(model.hunting: both the radial and the tangential part of the eccentricity count); a spall unloads
its tooth while the contact crosses it, and its sidebands grow with its length. The spall is
deeper than any deflection ("carries no load"), so where it lies in single contact the next pair
must first close its extended-contact gap: the STE spikes to 73 um. A pit of finite depth would cap
that spike at about its depth. A root crack (Chen and Shao 2011, model.stiffness) softens its tooth's
beam: the STE rises while that tooth meshes, most where it carries the load alone, and the
sidebands grow with the depth (here 25, 50 and 75 % of the way to the tooth's centre line, at 45
degrees).
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from _common import output_path
from model import load_pair
from model.hunting import hunting_period
from model.plots import save

TORQUE = 170.0
Z = 50
FAULT_TOOTH = 25  # the pinion tooth with the pitch error, the spall or the crack: mid-revolution in the plots
PITCH_ERROR = 5e-6  # on FAULT_TOOTH [m]
RUNOUT = 20e-6  # F_r of the pinion [m]
SPALLS_MM = (0.5, 1.0, 1.5)  # spall length along the diameter, from d = 149.5 mm up
CRACK_ANGLE = np.pi / 4  # nu, from the tooth's centre line [rad]
CRACK_FRACTIONS = (0.25, 0.5, 0.75)  # q sin(nu) / h_c: how far the crack tip has gone towards the centre line


def _row(axes, result, label):
    ax, ax_s = axes
    angle = result.gear_angle.ravel() * 180 / np.pi
    ax.plot(angle, result.static_transmission_error.ravel() * 1e6, lw=0.8, label=label)
    orders, amplitude = result.spectrum()
    keep = (orders > 0) & (orders <= 2 * Z + 5)
    ax_s.semilogy(orders[keep], np.maximum(amplitude[keep] * 1e6, 1e-5), ".-", lw=0.6, ms=3, label=label)
    return orders, amplitude


def _crack_depths() -> list[float]:
    """Crack depths q [m] whose tips lie CRACK_FRACTIONS of the way from the root to the centre line."""
    from model.loadshare import build_model
    from model.stiffness import crack_root_half_thickness

    h_c = crack_root_half_thickness(build_model(load_pair("B-1.37")).mesh.pinion)
    return [f * h_c / np.sin(CRACK_ANGLE) for f in CRACK_FRACTIONS]


def main(argv=None):
    path = output_path(__doc__, "fig_tooth_faults.png", argv)
    cases = [("pitch error", [(f"{PITCH_ERROR * 1e6:g} µm on pinion tooth {FAULT_TOOTH}",
                               {"pinion.flank_deviations": [PITCH_ERROR if i == FAULT_TOOTH else 0.0 for i in range(Z)]})]),
             ("run-out", [(f"pinion F_r = {RUNOUT * 1e6:g} µm", {"pinion.runout": RUNOUT})]),
             ("spall", [(f"spall of {mm:g} mm on pinion tooth {FAULT_TOOTH}",
                         {"pinion.spall_tooth": FAULT_TOOTH, "pinion.spall_diameters": [0.1495, 0.1495 + mm * 1e-3]})
                        for mm in SPALLS_MM]),
             ("root crack", [(f"crack of {q * 1e3:.2f} mm on pinion tooth {FAULT_TOOTH}",
                              {"pinion.crack_tooth": FAULT_TOOTH, "pinion.crack_depth": q, "pinion.crack_angle": CRACK_ANGLE})
                             for q in _crack_depths()])]
    nominal = hunting_period(load_pair("B-1.37"), TORQUE)
    fig, axes = plt.subplots(len(cases), 2, figsize=(14, 13))
    _, plain = nominal.spectrum()
    print(f"ideal teeth: mesh order {plain[Z] * 1e6:.3f} um, order 1 {plain[1] * 1e6:.1e} um")
    for row, (title, variants) in zip(axes, cases):
        _row(row, nominal, "ideal teeth")
        for label, overrides in variants:
            res = hunting_period(load_pair("B-1.37", overrides), TORQUE)
            _, amplitude = _row(row, res, label)
            print(f"{label}: order 1 {amplitude[1] * 1e6:.3f} um, order 2 {amplitude[2] * 1e6:.3f} um, "
                  f"sidebands {Z - 1}/{Z + 1} {amplitude[Z - 1] * 1e6:.4f}/{amplitude[Z + 1] * 1e6:.4f} um, "
                  f"mesh order {amplitude[Z] * 1e6:.3f} um, STE p-p {res.ste_peak_to_peak * 1e6:.2f} um")
        row[0].set_title(f"B-1.37 at {TORQUE:g} N.m, {title}: loaded STE over one revolution", fontsize=10)
        row[0].set_xlabel("gear rotation [deg]")
        row[0].set_ylabel("STE [µm]")
        row[1].set_title("order spectrum (mesh order 50)", fontsize=10)
        row[1].set_xlabel("order per gear revolution")
        row[1].set_ylabel("amplitude [µm]")
        for ax in row:
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
    fig.tight_layout()
    save(fig, path)
    print(path)


if __name__ == "__main__":
    sys.exit(main())
