"""A stepped sweep of B-1.37 at 170 N.m with a root crack on pinion tooth 25, through the FMU: the
order map and the growth of the sidebands, as a condition-monitoring engineer reads them.

    python examples/fig_crack_sweep.py [--points 61] [--fmin 500] [--fmax 3500] [-o FILE.png]

The FMU of a cracked pair carries its mesh over the hunting period (50 mesh cycles, one revolution
of both 50-tooth bodies): K_m and epsilon of every tooth pair, band-limited to mesh order 8
(model.hunting.band_limited_knots). At each mesh frequency f_m of the sweep (up, each point
starting from the last one's state) the FMU runs one revolution to settle and records the next one
at SAMPLES_PER_REVOLUTION steps: the DTE at uniform gear angle over one whole period, whose DFT is
exact in orders of the revolution. The mesh order is 50; a fault on one tooth adds the shaft orders
and the sidebands 50 +- k.

Three pairs, built and run the same way: healthy teeth, and a crack at 45 degrees whose tip lies
50 % and 75 % of the way from the root to the tooth's centre line (Chen and Shao 2011,
model.stiffness). Left: the order map of the deepest crack, amplitude against order and f_m.
Right: the first sidebands (orders 49 and 51, their rms) against f_m for the three pairs: they rise
with the depth and at the resonances (f_m = f_n and f_n / 2; the jump where the teeth start to
separate). The healthy teeth have none: what remains off the mesh orders (sidebands up to 3e-12 m,
other orders up to 1e-10 m, against 20 um at the mesh order) is what one revolution of settling
leaves. At the first point, 500 Hz, the response
is nearly quasi-static, and its sidebands are the loaded STE's of model.hunting.hunting_period
(printed beside them), an independent check of the FMU's tables and kernel.

A run-up would show the same lines, but its amplitude changes within each revolution near a
resonance, and that modulation leaks into the sidebands of healthy teeth too (at 3000 Hz/s, 0.1 um
against the crack's 0.01 um): a stepped sweep keeps each revolution periodic.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

TORQUE = 170.0
FAULT_TOOTH = 25
CRACK_ANGLE = math.pi / 4  # nu [rad]
CRACK_FRACTIONS = (0.0, 0.5, 0.75)  # q sin(nu) / h_c; 0: healthy teeth
SAMPLES_PER_REVOLUTION = 1024  # samples of one revolution: orders up to 512


def crack_depths() -> list[float]:
    """Crack depths q [m] whose tips lie CRACK_FRACTIONS of the way from the root to the centre line."""
    from model import load_pair
    from model.loadshare import build_model
    from model.stiffness import crack_root_half_thickness

    h_c = crack_root_half_thickness(build_model(load_pair("B-1.37")).mesh.pinion)
    return [f * h_c / math.sin(CRACK_ANGLE) for f in CRACK_FRACTIONS]


def build(depth: float, folder: Path) -> Path:
    """The FMU of B-1.37 with a crack of depth q [m] on pinion tooth 25 (none for q = 0)."""
    from gear_fmu.export.build import build_fmu
    from model import load_pair

    overrides = {}
    if depth > 0.0:
        overrides = {"pinion.crack_tooth": FAULT_TOOTH, "pinion.crack_depth": depth, "pinion.crack_angle": CRACK_ANGLE}
    name = f"crack_{depth * 1e6:.0f}um"
    return build_fmu(load_pair("B-1.37", overrides), folder / f"{name}.fmu", (150.0, 190.0), 3).path


def sweep(fmu: Path, frequencies, teeth: int = 50) -> np.ndarray:
    """The DTE [m] over one revolution at each mesh frequency [Hz], (points, SAMPLES_PER_REVOLUTION):
    one revolution to settle (one doStep; the FMU sub-steps it), then SAMPLES_PER_REVOLUTION steps,
    sampled after each, so row i holds q at the gear angles 2 pi (j + 1) / SAMPLES_PER_REVOLUTION."""
    from gear_fmu.systems.host import MeshFMU

    rows = np.empty((len(frequencies), SAMPLES_PER_REVOLUTION))
    speed = 2 * math.pi * frequencies[0] / teeth
    with MeshFMU(fmu, parameters={"pinion_torque": TORQUE, "gear_speed": float(speed)}) as mesh:
        vr_speed, vr_dte = mesh.vr("gear_speed"), mesh.vr("dte")
        for i, fm in enumerate(frequencies):
            speed = 2 * math.pi * fm / teeth
            revolution = 2 * math.pi / speed
            mesh.set_reals([vr_speed], [float(speed)])
            mesh.step(revolution)
            h = revolution / SAMPLES_PER_REVOLUTION
            for j in range(SAMPLES_PER_REVOLUTION):
                mesh.step(h)
                rows[i, j] = mesh.get_reals_vr([vr_dte])[0]
    return rows


def order_spectrum(rows: np.ndarray) -> np.ndarray:
    """Amplitudes [m] per order of the revolution (columns) for each row of one revolution."""
    spectrum = 2 * np.abs(np.fft.rfft(rows, axis=1)) / rows.shape[1]
    spectrum[:, 0] /= 2
    return spectrum


def _static_spectrum(depth: float) -> np.ndarray:
    """Amplitudes [m] per order of the loaded STE over the revolution (model.hunting, no FMU)."""
    from model import load_pair
    from model.hunting import hunting_period

    overrides = {}
    if depth > 0.0:
        overrides = {"pinion.crack_tooth": FAULT_TOOTH, "pinion.crack_depth": depth, "pinion.crack_angle": CRACK_ANGLE}
    return hunting_period(load_pair("B-1.37", overrides), TORQUE).spectrum()[1]


def sidebands(spectrum: np.ndarray, teeth: int = 50) -> np.ndarray:
    """rms of the first sidebands, orders z - 1 and z + 1, per revolution [m]."""
    return np.sqrt(0.5 * (spectrum[:, teeth - 1] ** 2 + spectrum[:, teeth + 1] ** 2))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=61, help="mesh frequencies of the sweep")
    ap.add_argument("--fmin", type=float, default=500.0, help="first mesh frequency [Hz]")
    ap.add_argument("--fmax", type=float, default=3500.0, help="last mesh frequency [Hz]")
    ap.add_argument("-o", "--output", default=str(HERE / "out" / "fig_crack_sweep.png"))
    args = ap.parse_args(argv)
    if not (0.0 < args.fmin < args.fmax and 2 <= args.points <= 2000):
        print("fig_crack_sweep: error: needs 0 < --fmin < --fmax [Hz] and --points in [2, 2000]", file=sys.stderr)
        return 2
    from model import load_pair, mesh_stiffness

    fn = mesh_stiffness(load_pair("B-1.37"), TORQUE).natural_frequency
    frequencies = np.linspace(args.fmin, args.fmax, args.points)
    depths = crack_depths()
    maps = []
    with tempfile.TemporaryDirectory(prefix="crack_sweep_") as folder:
        for fraction, depth in zip(CRACK_FRACTIONS, depths):
            spectrum = order_spectrum(sweep(build(depth, Path(folder)), frequencies))
            maps.append(spectrum)
            band = sidebands(spectrum)
            off_mesh = np.delete(spectrum[:, 1:151], [49, 99, 149], axis=1)  # every order but 50, 100, 150
            label = "healthy teeth" if depth == 0.0 else f"crack {fraction:.0%} of the way, q = {depth * 1e3:.2f} mm"
            static = sidebands(_static_spectrum(depth)[None, :])[0]
            print(
                f"{label}: sidebands 49/51 rms max {band.max() * 1e6:.4g} um at f_m = {frequencies[band.argmax()]:.0f} Hz, "
                f"at {frequencies[0]:.0f} Hz {band[0] * 1e6:.4g} um (static STE {static * 1e6:.4g} um); "
                f"largest order off 50/100/150 {off_mesh.max() * 1e6:.4g} um"
            )
    _plot(frequencies, np.arange(maps[0].shape[1]), maps, depths, fn, Path(args.output))
    print(f"f_n = {fn:.0f} Hz; wrote {args.output}")
    return 0


def _plot(centres, orders, maps, depths, fn: float, path: Path) -> None:
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    from model.plots import save

    fig, (ax_map, ax_band) = plt.subplots(1, 2, figsize=(13, 5.2), gridspec_kw={"width_ratios": [1.3, 1]})
    keep = orders <= 160
    image = ax_map.pcolormesh(orders[keep], centres, np.maximum(maps[-1][:, keep] * 1e6, 1e-4), shading="nearest",
                              norm=LogNorm(vmin=1e-4, vmax=maps[-1].max() * 1e6), cmap="magma")
    fig.colorbar(image, ax=ax_map, label="DTE amplitude per order [µm]")
    for k in (1, 2, 3):
        ax_map.axvline(50 * k, color="w", lw=0.5, ls=":")
    ax_map.axhline(fn, color="c", lw=0.8, ls="--")
    ax_map.text(2, fn, f" f_n = {fn:.0f} Hz", color="c", va="bottom", fontsize=8)
    fm = np.linspace(centres[0], centres[-1], 400)
    ridge = 50 * fn / fm  # f_n in orders of the revolution at each f_m: where a shaft order is resonant
    inside = ridge <= orders[keep][-1]
    ax_map.plot(ridge[inside], fm[inside], color="c", lw=0.8, ls="--")
    ax_map.text(ridge[inside][-1] + 2, fm[inside][-1], "order 50 f_n / f_m", color="c", fontsize=8, va="top")
    ax_map.set_xlabel("order of the revolution (mesh order 50; sidebands 50 ± k)")
    ax_map.set_ylabel("mesh frequency f_m [Hz]")
    ax_map.set_title(f"order map, crack on pinion tooth {FAULT_TOOTH} (q = {depths[-1] * 1e3:.2f} mm)")
    for fraction, depth, spectrum in zip(CRACK_FRACTIONS, depths, maps):
        label = "healthy teeth" if depth == 0.0 else f"crack {fraction:.0%}, q = {depth * 1e3:.2f} mm"
        label += " (what the settling leaves)" if depth == 0.0 else ""
        ax_band.semilogy(centres, np.maximum(sidebands(spectrum) * 1e6, 1e-12), lw=1.0, label=label)
    for k in (1, 2):
        ax_band.axvline(fn / k, color="0.5", lw=0.6, ls="--")
        ax_band.text(fn / k, 1.02, f"f_n/{k}" if k > 1 else "f_n", transform=ax_band.get_xaxis_transform(),
                     ha="center", fontsize=8)
    ax_band.set_xlabel("mesh frequency f_m [Hz]")
    ax_band.set_ylabel("first sidebands, orders 49 and 51 (rms) [µm]")
    ax_band.set_title("sideband growth with the crack", pad=14)
    ax_band.legend(loc="center right", fontsize=8)
    ax_band.grid(True, which="both", lw=0.3)
    fig.tight_layout()
    save(fig, path)


if __name__ == "__main__":
    sys.exit(main())
