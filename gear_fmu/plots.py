"""Figures of the dynamic results: stepped sweeps and the torque x frequency contour (Fig. 6.9).

Built with matplotlib's object API (``matplotlib.figure.Figure``), so this module neither needs nor
chooses a backend; only the CLI and the tests do.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from gear_fmu.analysis.sweep import Branch, SweepResult
from model.plots import save

__all__ = ["plot_sweep", "plot_contour", "mark_resonances"]


def mark_resonances(ax, fn: float, fmin: float, fmax: float) -> None:
    """Vertical lines at f_n and its fractions f_n/2, f_n/3, f_n/4 inside [fmin, fmax], named on a
    second frequency axis along the top, where no curve can cover the names. A name that would
    touch its neighbour's (f_n/3 and f_n/4 close together on a wide range) is raised above it."""
    ticks, names = [], []
    for k, label in ((1, "f_n"), (2, "f_n/2"), (3, "f_n/3"), (4, "f_n/4")):
        f = fn / k
        if fmin <= f <= fmax:
            ax.axvline(f, color="0.55", lw=0.8, ls=":")
            ticks.append(f)
            names.append(f"{label}\n{f:.0f} Hz")
    top = ax.secondary_xaxis("top")
    top.set_xticks(ticks, names, fontsize=7, color="0.3")
    top.tick_params(length=3, pad=1)
    if len(ticks) < 2:
        return
    ax.figure.draw_without_rendering()  # the names' extents at the figure's layout
    boxes = [t.get_window_extent() for t in top.get_xticklabels()]
    gap = 0.02 * ax.figure.dpi  # at least 0.02 in between two names on one level
    right = [-np.inf, -np.inf]  # the right end of the last name on the lower and the upper level
    level = [0] * len(ticks)
    for i in sorted(range(len(ticks)), key=lambda j: boxes[j].x0):
        level[i] = 0 if boxes[i].x0 >= right[0] + gap else 1
        right[level[i]] = boxes[i].x1
    if any(level):  # the raised names on a second axis whose labels sit two lines higher
        top.set_xticks(
            [t for t, up in zip(ticks, level) if not up],
            [n for n, up in zip(names, level) if not up],
            fontsize=7,
            color="0.3",
        )
        upper = ax.secondary_xaxis("top")
        upper.set_xticks(
            [t for t, up in zip(ticks, level) if up], [n for n, up in zip(names, level) if up], fontsize=7, color="0.3"
        )
        upper.tick_params(length=3, pad=1 + 2.4 * 7)


# The contact-state strip below a sweep: one row per branch, one colour per state and branch.
_STATE_COLOURS = {
    ("up", "apart"): "tab:orange",
    ("up", "back"): "tab:red",
    ("down", "apart"): "tab:purple",
    ("down", "back"): "tab:brown",
}


def _strip(ax, branch: Branch, flags: np.ndarray, row: int, color: str, label: str, lower: bool) -> None:
    """Mark the frequencies where ``flags`` holds on row ``row`` of the contact-state strip, in its
    upper half (teeth apart) or its ``lower`` half (back-flank contact), so that the two states of
    one branch never cover each other."""
    if not flags.any():
        return
    order = np.argsort(branch.mesh_frequency)
    ax.fill_between(
        branch.mesh_frequency[order],
        row - 0.4 if lower else row + 0.02,
        row - 0.02 if lower else row + 0.4,
        where=flags[order],
        step="mid",
        color=color,
        alpha=0.8,
        lw=0,
        label=label,
    )


def plot_sweep(results: SweepResult | list[SweepResult], path: str | Path, title: str | None = None) -> Path:
    """A_rms against mesh frequency, both branches, f_n and its fractions marked.

    The up branch is a solid line with dots, the down branch a dashed line with open circles drawn
    on top, so both stay visible where they coincide. A strip below, with one row per branch of the
    first result, marks where the teeth separate and where the back flank is hit, in a colour per
    branch and state.
    """
    results = results if isinstance(results, list) else [results]
    fig = Figure(figsize=(8.5, 5.4), layout="tight")
    ax, ax_state = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [5, 1]})
    for i, res in enumerate(results):
        color, down_color = f"C{2 * i}", f"C{2 * i + 1}"
        label = f"{res.pair}, T = {res.torque:g} N.m, ETC {'on' if res.etc else 'off'}"
        if res.up is not None:
            ax.plot(
                res.up.mesh_frequency,
                res.up.arms * 1e6,
                ".-",
                color=color,
                ms=3,
                lw=1.0,
                label=f"{label}, up",
                zorder=3,
            )
        if res.down is not None:
            ax.plot(
                res.down.mesh_frequency,
                res.down.arms * 1e6,
                "o--",
                color=down_color,
                mfc="none",
                ms=4,
                lw=0.9,
                label=f"{label}, down",
                zorder=4,
            )
    first = results[0]
    rows = [(d, getattr(first, d)) for d in ("up", "down") if getattr(first, d) is not None]
    for row, (direction, branch) in enumerate(reversed(rows)):
        _strip(
            ax_state,
            branch,
            branch.separation,
            row,
            _STATE_COLOURS[direction, "apart"],
            f"teeth apart ({direction})",
            lower=False,
        )
        _strip(
            ax_state,
            branch,
            branch.back_contact,
            row,
            _STATE_COLOURS[direction, "back"],
            f"back-flank contact ({direction})",
            lower=True,
        )
    ax_state.set_yticks(range(len(rows)), [f"{d} branch" for d, _ in reversed(rows)], fontsize=8)
    ax_state.set_ylim(-0.6, len(rows) - 0.4)
    if ax_state.get_legend_handles_labels()[0]:
        ax_state.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.05))
    else:
        ax_state.text(
            0.5,
            0.5,
            "the teeth stay in drive-flank contact on every step",
            transform=ax_state.transAxes,
            ha="center",
            va="center",
            fontsize=8,
            color="0.35",
        )
    ax_state.grid(alpha=0.3, axis="x")
    ax_state.set_xlabel("mesh frequency f_m [Hz]")
    ax.set_ylabel("A_rms of the DTE [µm]")
    ax.set_title(
        title
        or f"Stepped sweep via {first.via}: {first.settings.transient_cycles} transient + "
        f"{first.settings.recorded_cycles} recorded cycles per step; f_n = {first.natural_frequency:.0f} Hz"
    )
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.grid(alpha=0.3)
    mark_resonances(ax, first.natural_frequency, first.settings.fmin, first.settings.fmax)  # last: at the layout
    return save(fig, path)


def plot_contour(results: list[SweepResult], path: str | Path, direction: str = "up", title: str | None = None) -> Path:
    """Contour map of A_rms over pinion torque x mesh frequency (Fig. 6.9), one panel per ETC setting.

    All panels share one colour scale (and one colour bar), so equal colours are equal amplitudes.
    """
    groups: dict[bool, list[SweepResult]] = {}
    for res in results:
        groups.setdefault(res.etc, []).append(res)
    panels = []
    for etc, group in sorted(groups.items(), reverse=True):
        group = sorted(group, key=lambda r: r.torque)
        if len(group) < 2:
            raise ValueError(
                f"a contour needs at least two torques per ETC setting (ETC {'on' if etc else 'off'} has {len(group)})"
            )
        branches = [getattr(r, direction) for r in group]
        freq = branches[0].mesh_frequency
        order = np.argsort(freq)
        z = np.array([b.arms[order] for b in branches]) * 1e6
        panels.append((etc, group, freq[order], z))
    top = max(float(z.max()) for *_, z in panels)
    levels = MaxNLocator(nbins=30).tick_values(0.0, top if top > 0 else 1.0)  # round values, one set for all
    fig = Figure(figsize=(6.2 * len(panels) + 1.0, 4.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(panels)))
    for ax, (etc, group, freq, z) in zip(axes, panels):
        mesh = ax.contourf(freq, [r.torque for r in group], z, levels=levels, cmap="viridis")
        for r in group:
            for k in (1, 2, 3, 4):
                if freq.min() <= r.natural_frequency / k <= freq.max():
                    ax.plot(r.natural_frequency / k, r.torque, "w.", ms=3)
        ax.set_xlabel("mesh frequency f_m [Hz]")
        ax.set_ylabel("pinion torque T [N.m]")
        ax.set_title(f"{group[0].pair}, ETC {'on' if etc else 'off'}, stepping {direction} (dots: f_n/k)")
    fig.colorbar(mesh, ax=list(axes), label="A_rms [µm] (one scale for all panels)")
    if title:
        fig.suptitle(title)
    return save(fig, path)


_SPECIAL_MARKERS = {
    "fold": ("X", "k"),
    "period-doubling": ("D", "C3"),
    "torus": ("s", "C4"),
    "grazing": ("v", "C5"),
    "back-contact": ("^", "C6"),
}


def plot_response(
    response, path: str | Path, sweep: SweepResult | None = None, title: str | None = None, doubled=()
) -> Path:
    """A_rms of the periodic orbits against mesh frequency: stable branches solid, unstable dashed,
    the special points marked (folds X, period doublings diamonds, tori squares, grazing triangles down, back-flank contact triangles up),
    a stepped sweep's up and down points over them when given, and period-doubled branches
    (``doubled``, from :func:`gear_fmu.analysis.response.doubled_branch`) dotted, their f_m/2 order included.

    ``response`` is a :class:`gear_fmu.analysis.response_types.ResponseResult`."""
    fig = Figure(figsize=(8.5, 5.0), layout="tight")
    draw_response(fig.subplots(), response, sweep, title, doubled)
    return save(fig, path)


def draw_response(ax, response, sweep: SweepResult | None = None, title: str | None = None, doubled=()) -> None:
    """The picture of :func:`plot_response` on the axes ``ax``."""
    for k, branch in enumerate(doubled):
        ax.plot(
            [o.mesh_frequency for o in branch.orbits],
            [o.arms_with_subharmonic * 1e6 for o in branch.orbits],
            ":",
            color="C3",
            lw=1.4,
            label="period-doubled orbits (A_rms with f_m/2)" if k == 0 else None,
            zorder=3,
        )
    labelled = set()
    for branch in response.branches():
        f = [o.mesh_frequency for o in branch["orbits"]]
        a = [o.arms * 1e6 for o in branch["orbits"]]
        kind = "stable" if branch["stable"] else "unstable"
        ax.plot(
            f,
            a,
            "-" if branch["stable"] else "--",
            color="C0" if branch["stable"] else "C1",
            lw=1.6 if branch["stable"] else 1.2,
            label=f"periodic orbits, {kind}" if kind not in labelled else None,
            zorder=3,
        )
        labelled.add(kind)
    if sweep is not None:
        for direction, marker, colour in (("up", ".", "0.35"), ("down", "o", "C2")):
            branch = getattr(sweep, direction)
            if branch is not None and len(branch.mesh_frequency):
                ax.plot(
                    branch.mesh_frequency,
                    branch.arms * 1e6,
                    marker,
                    color=colour,
                    mfc="none" if marker == "o" else colour,
                    ms=3.5 if marker == "o" else 2.5,
                    ls="none",
                    label=f"stepped sweep, {direction}",
                    zorder=2,
                )
    for kind, (marker, colour) in _SPECIAL_MARKERS.items():
        points = [p for p in response.special_points if p.kind == kind]
        if points:
            ax.plot(
                [p.mesh_frequency for p in points],
                [p.arms * 1e6 for p in points],
                marker,
                color=colour,
                ms=8 if kind == "fold" else 6,
                ls="none",
                label=f"{kind} ({', '.join(f'{p.mesh_frequency:.0f}' for p in points)} Hz)",
                zorder=5,
            )
    ax.set_xlabel("mesh frequency f_m [Hz]")
    ax.set_ylabel("A_rms [µm]")
    ax.set_title(
        title
        or f"{response.pair}, T = {response.torque:g} N.m, ETC {'on' if response.etc else 'off'}: periodic orbits by "
        "shooting and continuation"
    )
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    mark_resonances(ax, response.natural_frequency, response.settings.fmin, response.settings.fmax)  # last
