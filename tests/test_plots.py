"""The figures read as they should: what a reader relies on is checked on the artists.

* Sweep: each branch's separation and back-flank contact get their own row and colour in the
  contact-state strip, named by branch; f_n and its fractions are named on an axis along the top.
* Stiffness: each load-share curve is named by the paper's pair number and by its tooth_offset; the
  legends lie beside the axes, not over the curves.
* No plot label says "um" for micrometres.
"""

import matplotlib

matplotlib.use("Agg")

import re
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from gear_fmu import plots as sweep_plots
from gear_fmu.analysis.sweep import Branch, SweepResult, SweepSettings
from model import load_pair, mesh_stiffness, ModelOptions
from model import plots as model_plots


def _branch(direction, f, apart, back):
    n = f.size
    return Branch(direction, f, np.linspace(2e-6, 9e-6, n), np.zeros(n), np.zeros((n, 3)), np.zeros(n), apart, back)


def _figure(monkeypatch):
    """Capture the Figure a plot function saves."""
    made = []
    monkeypatch.setattr(sweep_plots, "save", lambda fig, path: made.append(fig) or Path(path))
    monkeypatch.setattr(model_plots, "save", lambda fig, path: made.append(fig) or Path(path))
    return made


def test_the_sweep_strip_names_and_colours_each_branch(monkeypatch):
    made = _figure(monkeypatch)
    f = np.linspace(500.0, 3500.0, 31)
    up = _branch("up", f, (f > 2600) & (f < 3100), np.zeros(31, bool))
    down = _branch("down", f[::-1], ((f > 2100) & (f < 3100))[::-1], ((f > 2150) & (f < 2250))[::-1])
    res = SweepResult(pair="B-1.37", torque=170.0, etc=True, natural_frequency=2908.0,
                      settings=SweepSettings(fmin=500.0, fmax=3500.0, steps=31), via="fmu")
    res.up, res.down = up, down
    sweep_plots.plot_sweep(res, "x.png")
    (fig,) = made
    ax, strip = fig.axes
    handles, labels = strip.get_legend_handles_labels()
    assert sorted(labels) == ["back-flank contact (down)", "teeth apart (down)", "teeth apart (up)"]
    colours = {label: tuple(h.get_facecolor()[0][:3]) for h, label in zip(handles, labels)}
    assert len(set(colours.values())) == 3  # up and down separation no longer share a colour
    assert [t.get_text() for t in strip.get_yticklabels()] == ["down branch", "up branch"]
    (top,) = ax.child_axes  # the resonances are named on a frequency axis along the top, off the curves
    names = [t.get_text() for t in top.get_xticklabels()]
    assert names == ["f_n\n2908 Hz", "f_n/2\n1454 Hz", "f_n/3\n969 Hz", "f_n/4\n727 Hz"]
    assert np.allclose(top.get_xticks(), [2908.0, 1454.0, 969.333, 727.0], atol=0.01)
    assert not ax.texts


def test_the_stiffness_legends_name_the_offsets_and_sit_beside_the_curves(monkeypatch):
    made = _figure(monkeypatch)
    pair = load_pair("B-1.37")
    on = mesh_stiffness(pair, 170.0, points=60)
    off = mesh_stiffness(pair, 170.0, points=60, options=ModelOptions(etc=False))
    model_plots.plot_stiffness(on, off, "x.png")
    (fig,) = made
    fig.canvas.draw()
    ax1, ax2, ax3 = fig.axes
    labels = [t.get_text() for t in ax2.get_legend().get_texts()]
    assert "ρ of pair 1 (offset 0), ETC on" in labels and "ρ of pair 2 (offset 1), ETC on" in labels
    ste = [t.get_text() for t in ax3.get_legend().get_texts()]  # the STE an NVH engineer looks for
    assert any(t.startswith("loaded STE, ETC on") for t in ste) and any("4 harmonics (an FMU's)" in t for t in ste)
    for ax in (ax1, ax2, ax3):
        assert ax.get_legend().get_window_extent().x0 >= ax.get_window_extent().x1


def test_no_plot_says_um_for_micrometres():
    roots = [Path("gear_fmu/plots.py"), Path("model/plots.py"), *sorted(Path("examples").glob("*.py"))]
    here = Path(__file__).resolve().parent.parent
    plotting = re.compile(r"(set_ylabel|set_xlabel|set_title|label=|colorbar|\.text\()")
    offenders = []
    for path in roots:
        for number, line in enumerate((here / path).read_text(encoding="utf-8").splitlines(), 1):
            if plotting.search(line) and re.search(r"\[um\]|\d um\b|\} um\b", line):
                offenders.append(f"{path}:{number}: {line.strip()}")
    assert offenders == []


def test_the_resonance_names_never_touch_and_the_strip_keeps_each_state_apart(monkeypatch):
    """Pair A's f_n/4 and f_n/3 (3234 and 4313 Hz on a 2-16 kHz sweep) were printed into each other
    ("3234 Hz4313 Hz"): the one that would touch its neighbour is raised above it. In the strip,
    a branch's back-flank contact (lower half of its row) no longer covers its separation (upper)."""
    made = _figure(monkeypatch)
    f = np.linspace(2000.0, 16000.0, 41)
    up = _branch("up", f, (f > 12000) & (f < 14000), np.zeros(41, bool))
    down = _branch("down", f[::-1], ((f > 11000) & (f < 14000))[::-1], ((f > 11000) & (f < 11800))[::-1])
    res = SweepResult(pair="A", torque=79.9, etc=True, natural_frequency=12938.0,
                      settings=SweepSettings(fmin=2000.0, fmax=16000.0, steps=41), via="fmu")
    res.up, res.down = up, down
    sweep_plots.plot_sweep(res, "x.png")
    (fig,) = made
    fig.canvas.draw()
    ax, strip = fig.axes
    labels = [t for top in ax.child_axes for t in top.get_xticklabels()]
    assert sorted(t.get_text() for t in labels) == ["f_n\n12938 Hz", "f_n/2\n6469 Hz", "f_n/3\n4313 Hz", "f_n/4\n3234 Hz"]
    boxes = [t.get_window_extent() for t in labels]
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            assert not a.overlaps(b), (a, b)
    assert len(ax.child_axes) == 2  # one name raised onto a second axis, the others where they were
    spans = {}
    for collection in strip.collections:
        ys = np.concatenate([p.vertices[:, 1] for p in collection.get_paths()])
        spans[collection.get_label()] = (ys.min(), ys.max())
    apart, back = spans["teeth apart (down)"], spans["back-flank contact (down)"]
    assert back[1] <= apart[0]  # the lower half and the upper half of one row: no overlap
