"""The whole frequency response of B-1.37 by continuation of periodic orbits, and its folds against torque.

(a) At 170 N.m: the stable branches (solid), the unstable one joining them (dashed), the folds and
grazing points, with the default stepped sweep's up and down points over them.
(b) The fold frequencies from 120 to 240 N.m (a response study, ``run_study(kind="response")``),
with the stepped sweeps' jump frequencies at the same torques (a sweep study) on them.

``--pair`` draws another pair, at the same fractions of its nominal torque.
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from _common import pair_and_output
from gear_fmu.plots import draw_response
from gear_fmu.analysis.response import ResponseSettings
from gear_fmu.analysis.study import StudyCase, fold_rows, run_study
from gear_fmu.analysis.sweep import SweepSettings
from model.plots import save

TORQUES = np.array([120.0, 145.0, 170.0, 195.0, 220.0, 240.0])


def main(argv=None):
    pair, path, _ = pair_and_output(__doc__, "fig_response.png", argv)
    torques = np.array([pair.torque(t) for t in TORQUES])
    cases = [StudyCase(pair.name, float(t)) for t in torques]
    defaults = SweepSettings()
    range_ = {"fmin": pair.frequency(defaults.fmin), "fmax": pair.frequency(defaults.fmax)}
    responses = run_study(cases, ResponseSettings(**range_), kind="response")
    sweeps = run_study(cases, SweepSettings(**range_))
    fig, (ax, ax_folds) = plt.subplots(1, 2, figsize=(14, 5.2), gridspec_kw={"width_ratios": [3, 2]})
    nominal = int(np.argmin(np.abs(torques - pair.nominal_torque)))
    draw_response(ax, responses[nominal], sweeps[nominal],
                  title=f"(a) {pair.label} at {responses[nominal].torque:g} N.m: periodic orbits and the stepped sweep")
    folds = [row for row in fold_rows(responses) if row["kind"] == "fold"]
    ax_folds.plot([r["mesh_frequency"] for r in folds], [r["torque"] for r in folds], "X", color="k", ms=7,
                  label="folds (continuation)")
    for direction, marker, colour in (("up", ">", "C0"), ("down", "<", "C2")):
        jumps = [(f, s.torque) for s in sweeps for f in getattr(s, direction).jumps]
        ax_folds.plot([f for f, _ in jumps], [t for _, t in jumps], marker, color=colour, mfc="none", ms=9,
                      label=f"stepped sweep jumps, {direction}")
    ax_folds.set_xlabel("mesh frequency [Hz]")
    ax_folds.set_ylabel("pinion torque T [N.m]")
    ax_folds.set_title("(b) where the jumps happen: folds against torque")
    ax_folds.grid(alpha=0.3)
    ax_folds.legend(fontsize=8)
    save(fig, path)
    for response, sweep in zip(responses, sweeps):
        fold_text = ", ".join(f"{f:.1f}" for f in response.folds())
        print(f"T = {response.torque:g} N.m: folds at {fold_text} Hz; sweep jumps up "
              f"{', '.join(f'{f:.1f}' for f in sweep.up.jumps) or '-'}, down "
              f"{', '.join(f'{f:.1f}' for f in sweep.down.jumps) or '-'} Hz; "
              f"continuation {response.elapsed_seconds:.2f} s, sweep {sweep.elapsed_seconds:.2f} s")
    print(path)


if __name__ == "__main__":
    sys.exit(main())
