"""Harmonic analysis of sampled transmission errors, and where a swept amplitude jumps."""

from __future__ import annotations

import numpy as np

__all__ = ["harmonic_amplitudes", "jump_frequencies", "confirmed_jumps", "JUMP_FACTOR", "JUMP_WINDOW"]

# An amplitude that changes by more than this factor within JUMP_WINDOW of the frequency is a jump.
JUMP_FACTOR = 1.5
JUMP_WINDOW = 0.01


def harmonic_amplitudes(samples: np.ndarray, samples_per_cycle: int, orders: int = 3) -> np.ndarray:
    """Amplitudes of mesh harmonics 1..orders of samples taken uniformly over whole cycles (exact DFT)."""
    n = len(samples)
    if n % samples_per_cycle:
        raise ValueError("the record must hold whole mesh cycles")
    j = np.arange(n)
    k = np.arange(1, orders + 1)[:, None]
    basis = np.exp(-2j * np.pi * k * j / samples_per_cycle)
    return 2.0 * np.abs(basis @ samples) / n


def jump_frequencies(
    frequency: np.ndarray, amplitude: np.ndarray, factor: float = JUMP_FACTOR, window: float = JUMP_WINDOW
) -> list[float]:
    """Frequencies [Hz] where a stepped sweep jumps: the amplitude changes by more than ``factor``
    within ``window`` (a fraction of the frequency, and at least one step).

    Nonlinear resonances of a mesh with backlash jump up or down (Section 5.2 of the paper); on a
    fine frequency grid a jump can spread over a few steps while the state settles on the new
    branch, hence the window rather than a per-step test. Each jump is reported once, at the first
    frequency (in sweep order) that shows the new amplitude. A linear resonance with the paper's
    damping changes by far less within 1 % of its frequency.
    """
    return [float(np.asarray(frequency, dtype=float)[i]) for i, _ in _jumps(frequency, amplitude, factor, window)]


def _jumps(frequency, amplitude, factor: float, window: float) -> list[tuple[int, np.ndarray]]:
    """(i, near) of each jump of :func:`jump_frequencies`: its index in sweep order, and the indices
    of the earlier samples it is compared with (those within ``window``, and at least the step
    before)."""
    if factor <= 1.0:
        raise ValueError(f"factor must be > 1 (got {factor})")
    f = np.asarray(frequency, dtype=float)
    a = np.maximum(np.asarray(amplitude, dtype=float), np.finfo(float).tiny)
    jumps: list[tuple[int, np.ndarray]] = []
    previous_hit = False
    for i in range(1, len(f)):
        back = np.union1d(np.nonzero(np.abs(f[:i] - f[i]) <= window * abs(f[i]))[0], [i - 1])
        ratio = a[i] / a[back]
        hit = bool(np.any(ratio > factor) or np.any(ratio < 1.0 / factor))
        if hit and not previous_hit:
            jumps.append((i, back))
        previous_hit = hit
    return jumps


def confirmed_jumps(
    frequency: np.ndarray,
    amplitude: np.ndarray,
    other_frequency: np.ndarray,
    other_amplitude: np.ndarray,
    factor: float = JUMP_FACTOR,
    window: float = JUMP_WINDOW,
) -> list[float]:
    """The jumps of one sweep direction (:func:`jump_frequencies`) that the other direction confirms.

    A jump of a nonlinear resonance is a change between two steady states that coexist over a band
    (the hysteresis of Section 5.2): next to the jump, at the last frequency before it or at those
    that show the new amplitude, the sweep in the other direction sits on the other state, and the
    two amplitudes differ by more than ``factor``. A narrow peak that both directions pass (a
    superharmonic resonance sampled once), or a steep flank that a coarse grid cuts into large
    steps, has the same amplitude both ways: it is not a jump, and is left out. The other
    direction's amplitudes are interpolated linearly in frequency; without them (one direction
    swept) every jump is kept.
    """
    jumps = _jumps(frequency, amplitude, factor, window)
    f = np.asarray(frequency, dtype=float)
    other_f = np.asarray(other_frequency, dtype=float)
    if other_f.size < 2:
        return [float(f[i]) for i, _ in jumps]
    order = np.argsort(other_f)
    other_f = other_f[order]
    other_a = np.maximum(np.asarray(other_amplitude, dtype=float)[order], np.finfo(float).tiny)
    a = np.maximum(np.asarray(amplitude, dtype=float), np.finfo(float).tiny)
    kept = []
    for i, back in jumps:
        near = np.union1d(back, [i])  # the samples the jump is judged on, and its own
        ratio = a[near] / np.interp(f[near], other_f, other_a)
        if np.any(ratio > factor) or np.any(ratio < 1.0 / factor):
            kept.append(float(f[i]))
    return kept
