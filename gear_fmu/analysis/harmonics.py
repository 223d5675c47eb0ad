"""Harmonic analysis of sampled transmission errors, and where a swept amplitude jumps."""

from __future__ import annotations

import numpy as np

__all__ = ["harmonic_amplitudes", "jump_frequencies", "JUMP_FACTOR", "JUMP_WINDOW"]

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
    if factor <= 1.0:
        raise ValueError(f"factor must be > 1 (got {factor})")
    f = np.asarray(frequency, dtype=float)
    a = np.maximum(np.asarray(amplitude, dtype=float), np.finfo(float).tiny)
    jumps: list[float] = []
    previous_hit = False
    for i in range(1, len(f)):
        back = np.nonzero(np.abs(f[:i] - f[i]) <= window * abs(f[i]))[0]
        back = back if len(back) else np.array([i - 1])
        back = np.union1d(back, [i - 1])
        ratio = a[i] / a[back]
        hit = bool(np.any(ratio > factor) or np.any(ratio < 1.0 / factor))
        if hit and not previous_hit:
            jumps.append(float(f[i]))
        previous_hit = hit
    return jumps
