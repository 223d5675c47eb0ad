"""Figures of the dynamic results (matplotlib, non-interactive backend)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from model.plots import save  # noqa: E402

from .sweep import SweepResult  # noqa: E402

__all__ = ["plot_sweep", "mark_resonances"]


def mark_resonances(ax, fn: float, fmin: float, fmax: float) -> None:
    """Vertical lines at f_n and its fractions f_n/2, f_n/3, f_n/4 inside [fmin, fmax]."""
    for k, label in ((1, "f_n"), (2, "f_n/2"), (3, "f_n/3"), (4, "f_n/4")):
        f = fn / k
        if fmin <= f <= fmax:
            ax.axvline(f, color="0.55", lw=0.8, ls=":")
            ax.text(f, 1.0, f" {label}", transform=ax.get_xaxis_transform(), va="top", fontsize=8, color="0.35")


def plot_sweep(results: SweepResult | list[SweepResult], path: str | Path, title: str | None = None) -> Path:
    """A_rms against mesh frequency, stepping up (dots) and down (circles), f_n and fractions marked."""
    results = results if isinstance(results, list) else [results]
    fig, ax = plt.subplots(figsize=(8, 4.6))
    for i, res in enumerate(results):
        color, down_color = f"C{2 * i}", f"C{2 * i + 1}"
        label = f"{res.pair}, T = {res.torque:g} N.m, ETC {'on' if res.etc else 'off'}"
        if res.up is not None:
            ax.plot(res.up.mesh_frequency, res.up.arms * 1e6, ".-", color=color, ms=3, lw=0.8, label=f"{label}, up")
        if res.down is not None:
            ax.plot(res.down.mesh_frequency, res.down.arms * 1e6, "o", color=down_color, mfc="none", ms=3.5, lw=0.8, label=f"{label}, down")
    first = results[0]
    mark_resonances(ax, first.natural_frequency, first.settings.fmin, first.settings.fmax)
    ax.set_xlabel("mesh frequency f_m [Hz]")
    ax.set_ylabel("A_rms of the DTE [um]")
    ax.set_title(title or f"Stepped sweep via {first.via}: {first.settings.transient_cycles} transient + "
                 f"{first.settings.recorded_cycles} recorded cycles per step; f_n = {first.natural_frequency:.0f} Hz")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    return save(fig, path)
