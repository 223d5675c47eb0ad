"""The Harris map's dynamic counterpart: the DTE at resonance against torque, with and without relief.

B-1.37 unmodified and with 12 um of linear tip relief on both bodies from d = 152.5 mm. For each
torque, a stepped sweep up through the primary resonance (2000-3300 Hz) gives the peak A_rms of the
DTE; beside it, the loaded STE's peak-to-peak, the static Harris map. With the unloaded
transmission error in the dynamics (Eqs. 3.4, 3.6) the relief lowers the resonance where it flattens
the STE's first harmonic, towards 200 N.m. With the paper's Eq. 3.7 (epsilon neglected,
unloaded_error_enabled = false, the FMU before it carried epsilon) the relieved pair resonated
almost as hard as the unmodified one at the design load, and at light loads the relief's own
excitation was missing: the relief's effect came out backwards.
"""

import sys
import uuid

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from _common import output_path
from gear_fmu.export.build import fmu_tables
from gear_fmu.analysis.sweep import SweepSettings, run_sweep
from model import build_model, load_pair, mesh_stiffness
from model.plots import save

RELIEF = {"tip_relief": 12e-6, "tip_relief_start_diameter": 0.1525}
TORQUES = np.arange(40.0, 201.0, 20.0)
SETTINGS = SweepSettings(fmin=2000.0, fmax=3300.0, steps=66, direction="up", transient_cycles=40, recorded_cycles=10)


def peaks(tables, epsilon: bool) -> np.ndarray:
    """Peak A_rms [m] of the up sweep at each torque."""
    return np.array([run_sweep(tables, float(t), SETTINGS, via="direct",
                               parameters={"unloaded_error_enabled": epsilon}).up.arms.max() for t in TORQUES])


def main(argv=None):
    path = output_path(__doc__, "fig_dynamic_harris.png", argv)
    pairs = {"unmodified": load_pair("B-1.37"), "relief": load_pair("B-1.37", RELIEF)}
    tables = {name: dict(fmu_tables(pair), model_name=f"GearMesh_{name}", guid=str(uuid.uuid5(uuid.NAMESPACE_URL, name)))
              for name, pair in pairs.items()}  # the direct path runs the slave on the tables of an FMU
    curves = {
        "unmodified": peaks(tables["unmodified"], True),
        "relief": peaks(tables["relief"], True),
        "relief, epsilon neglected (Eq. 3.7)": peaks(tables["relief"], False),
    }
    ste = {name: np.array([mesh_stiffness(build_model(pair), float(t)).ste_peak_to_peak for t in TORQUES])
           for name, pair in pairs.items()}
    fig, (ax, ax_s) = plt.subplots(1, 2, figsize=(13, 4.8))
    styles = {"unmodified": "-o", "relief": "-s", "relief, epsilon neglected (Eq. 3.7)": "--^"}
    for name, values in curves.items():
        ax.plot(TORQUES, values * 1e6, styles[name], label=name)
    for t, a, b, c in zip(TORQUES, *curves.values()):
        print(f"T = {t:.0f} N.m: peak A_rms unmodified {a * 1e6:.3f} um, relief {b * 1e6:.3f} um, "
              f"relief without epsilon {c * 1e6:.3f} um")
    ax.set_xlabel("pinion torque T [N.m]")
    ax.set_ylabel("peak A_rms of the DTE, 2000-3300 Hz up [µm]")
    ax.set_title("B-1.37 at the primary resonance: 12 µm tip relief on both bodies from d = 152.5 mm")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    for name, values in ste.items():
        ax_s.plot(TORQUES, values * 1e6, styles[name], label=name)
    ax_s.set_xlabel("pinion torque T [N.m]")
    ax_s.set_ylabel("loaded STE peak-to-peak [µm]")
    ax_s.set_title("the static Harris map of the same pairs")
    ax_s.legend(fontsize=8)
    ax_s.grid(alpha=0.3)
    save(fig, path)
    print(path)


if __name__ == "__main__":
    sys.exit(main())
