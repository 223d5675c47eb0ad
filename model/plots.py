"""Figures of the static model.

Built with matplotlib's object API (``matplotlib.figure.Figure``), so this module neither needs nor
chooses a backend; only the CLI and the tests do.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from .mesh import MeshStiffness, truncated_transmission_error

__all__ = ["plot_stiffness", "plot_hunting", "plot_geometry", "save", "pair_colour", "pair_label"]

_PAIR_COLOURS = {-1: "C2", 0: "C0", 1: "C3", 2: "C1", 3: "C4"}


def pair_colour(offset: int) -> str:
    """One colour per tooth pair across figures: pair 1 (offset 0) blue, pair 2 red, pair 3 orange."""
    return _PAIR_COLOURS.get(offset, "C7")


def save(fig, path: str | Path) -> Path:
    """Write a figure to ``path`` (PNG), creating the folder; a pyplot-managed figure is closed after."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if fig.get_layout_engine() is None:
        fig.set_layout_engine("tight")
    fig.savefig(path, dpi=130, bbox_inches="tight")
    if getattr(fig.canvas, "manager", None) is not None:  # made by pyplot (the examples): release it
        import matplotlib.pyplot as plt

        plt.close(fig)
    return path


def pair_label(offset: int) -> str:
    """The name of the tooth pair with ``tooth_offset`` j: the paper's pair j + 1 (j = 0 is pair 1, j = 1
    pair 2), with the offset of the JSON and of ``MeshStiffness.tooth_offset`` beside it."""
    if offset >= 0:
        return f"pair {offset + 1} (offset {offset})"
    return f"pair ahead of pair 1 (offset {offset})"


def plot_stiffness(with_etc: MeshStiffness, without_etc: MeshStiffness, path: str | Path) -> Path:
    """Mesh-stiffness waveform with and without ETC (top), the load-sharing ratios (middle) and the
    loaded static transmission error (bottom), with the STE of ``with_etc``'s harmonics beside it
    (:func:`model.mesh.truncated_transmission_error`: what an FMU of that many shows).

    Each pair keeps its colour (:func:`pair_colour`) and is named by the paper's number and by its
    ``tooth_offset``; the legends sit beside the axes, off the curves."""
    fig = Figure(figsize=(10.5, 9.0), layout="tight")
    ax1, ax2, ax3 = fig.subplots(3, 1, sharex=True)
    deg = 180.0 / math.pi
    for res, style, label in ((without_etc, "--", "ETC off (theoretical intervals)"), (with_etc, "-", "ETC on")):
        ax1.plot(
            res.mesh_position * deg,
            res.mesh_stiffness / 1e8,
            style,
            label=f"{label}, K0 = {res.mean_stiffness / 1e8:.3f}e8 N/m",
        )
        for offset, share in zip(res.tooth_offset, res.load_share):
            ax2.plot(
                res.mesh_position * deg,
                share,
                style,
                color=pair_colour(offset),
                label=f"ρ of {pair_label(offset)}, {label}",
            )
        ax3.plot(
            res.mesh_position * deg,
            res.static_transmission_error * 1e6,
            style,
            color="C0",
            label=f"loaded STE, {label}, {res.ste_peak_to_peak * 1e6:.3f} µm p-p",
        )
    harmonics = len(with_etc.harmonic_amplitude)
    truncated = truncated_transmission_error(with_etc, harmonics)
    ax3.plot(
        with_etc.mesh_position * deg,
        truncated * 1e6,
        ":",
        color="C3",
        label=f"its {harmonics} harmonics (an FMU's), {(truncated.max() - truncated.min()) * 1e6:.3f} µm p-p",
    )
    for b in with_etc.beta[1:3]:
        for ax in (ax1, ax2, ax3):
            ax.axvline(b * deg, color="0.6", lw=0.8)
    ax1.set_ylabel("mesh stiffness K_m [1e8 N/m]")
    ax1.set_title(
        f"{with_etc.pair} at T = {with_etc.torque:g} N.m: ICR {with_etc.involute_contact_ratio:.3f}, "
        f"ECR {with_etc.extended_contact_ratio:.3f} ({with_etc.plane}, {with_etc.foundation} foundation)"
    )
    ax1.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax2.set_ylabel("load share ρ = R_bp F / T")
    ax2.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax2.set_ylim(-0.05, 1.05)
    ax3.set_ylabel("loaded STE Δ [µm]")
    ax3.set_xlabel("mesh position α (action angle of pinion tooth 1) [deg]; grey: β2, β3")
    ax3.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return save(fig, path)


def plot_hunting(result, path: str | Path, orders: int | None = None) -> Path:
    """The loaded STE over the hunting period against the gear's rotation, and its spectrum in orders
    of the gear revolution (``model.hunting.HuntingPeriod``); the spectrum up to ``orders``
    (default twice the mesh order)."""
    fig = Figure(figsize=(12, 7))
    ax, ax_s = fig.subplots(2, 1)
    angle = result.gear_angle.ravel() * 180 / math.pi
    ax.plot(angle, result.static_transmission_error.ravel() * 1e6, lw=0.8, label="loaded STE")
    ax.plot(angle, result.unloaded_transmission_error.ravel() * 1e6, lw=0.8, label="unloaded TE epsilon")
    ax.set_xlabel("gear rotation [deg]")
    ax.set_ylabel("transmission error [µm]")
    ax.set_title(f"{result.pair} at {result.torque:g} N.m over the hunting period ({result.cycles} mesh cycles)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    o, a = result.spectrum()
    top = orders or 2 * result.teeth_gear + 5
    keep = (o > 0) & (o <= top)
    peak = a[keep].max() * 1e6  # [um]
    floor = 1e-4 * peak  # four decades shown
    ax_s.vlines(o[keep], floor, np.maximum(a[keep] * 1e6, floor), lw=1.2)
    ax_s.set_yscale("log")
    ax_s.set_ylim(floor, 2 * peak)
    ax_s.set_xlabel("order (per gear revolution); the mesh order is z_g")
    ax_s.set_ylabel("STE amplitude [µm]")
    ax_s.grid(alpha=0.3)
    return save(fig, path)


def plot_geometry(pair, alpha: float | None, path: str | Path) -> Path:
    """Both tooth profiles in mesh at mesh position ``alpha`` [rad] (default: pair 1 at the pitch
    point), with the base, reference, operating pitch, tip and root circles, the line of action and
    the contact points (:mod:`model.outline`); zoomed on the mesh."""
    from .geometry import mesh_geometry
    from .outline import body_outline, dimensions, mesh_placement

    mesh = mesh_geometry(pair)
    alpha = mesh.beta1 if alpha is None else alpha
    place = mesh_placement(mesh, alpha)
    dims = dimensions(pair)
    fig = Figure(figsize=(9, 8), layout="tight")
    ax = fig.subplots()
    centres = {"pinion": (0.0, 0.0), "gear": (mesh.centre_distance, 0.0)}
    t = np.linspace(0, 2 * math.pi, 721)
    mm = 1e3
    for label, body, angle, colour in (
        ("pinion", mesh.pinion, place["pinion_tooth_angle"], "C0"),
        ("gear", mesh.gear, place["gear_tooth_angle"], "C3"),
    ):
        cx, cy = centres[label]
        pts = body_outline(pair, body, angle)
        ax.plot(
            (cx + pts[:, 0]) * mm,
            (cy + pts[:, 1]) * mm,
            color=colour,
            lw=1.4,
            label=f"{label} (z = {body.teeth}, x = {body.profile_shift:+.4g})",
        )
        rw = body.base_radius / math.cos(mesh.pressure_angle)
        for radius, style, name in (
            (body.base_radius, (0, (6, 3)), "base"),
            (body.pitch_radius, (0, (1, 2)), "reference"),
            (rw, (0, (8, 2, 1, 2)), "operating pitch"),
            (body.tip_radius, "-", "tip"),
            (body.root_radius, "-", "root"),
        ):
            ax.plot(
                (cx + radius * np.cos(t)) * mm,
                (cy + radius * np.sin(t)) * mm,
                ls=style,
                lw=0.6,
                color=colour,
                alpha=0.7,
                label=f"{label} circles: base, reference, operating pitch, tip, root" if name == "base" else None,
            )
    loa = place["line_of_action"] * mm
    ax.plot(
        loa[:, 0], loa[:, 1], "k-", lw=0.9, label=f"line of action (α_w = {dims['working_pressure_angle_deg']:.4f}°)"
    )
    if len(place["contacts"]):
        c = place["contacts"] * mm
        ax.plot(c[:, 0], c[:, 1], "o", color="k", ms=6, mfc="gold", label="contact points")
    rwp = mesh.pinion.base_radius / math.cos(mesh.pressure_angle)
    span = 3.2 * pair.module * mm
    ax.set_xlim(rwp * mm - span, rwp * mm + span)
    ax.set_ylim(-span, span)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm] (pinion centre at 0, gear centre at a)")
    ax.set_ylabel("y [mm]")
    ax.set_title(
        f"{pair.name}: a = {mesh.centre_distance * mm:.4f} mm, ε_α = {mesh.contact_ratio:.4f}, "
        f"mesh position α = {math.degrees(alpha):.3f}°"
    )
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return save(fig, path)
