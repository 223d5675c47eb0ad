"""Harmonic analysis of sampled transmission errors, and where a swept amplitude jumps."""

from __future__ import annotations

import numpy as np

__all__ = ["harmonic_amplitudes", "jump_frequencies", "JUMP_FACTOR"]

# An amplitude that changes by more than this factor from one frequency step to the next is a jump.
JUMP_FACTOR = 1.5


def harmonic_amplitudes(samples: np.ndarray, samples_per_cycle: int, orders: int = 3) -> np.ndarray:
    """Amplitudes of mesh harmonics 1..orders of samples taken uniformly over whole cycles (exact DFT)."""
    n = len(samples)
    if n % samples_per_cycle:
        raise ValueError("the record must hold whole mesh cycles")
    j = np.arange(n)
    k = np.arange(1, orders + 1)[:, None]
    basis = np.exp(-2j * np.pi * k * j / samples_per_cycle)
    return 2.0 * np.abs(basis @ samples) / n


def jump_frequencies(frequency: np.ndarray, amplitude: np.ndarray, factor: float = JUMP_FACTOR) -> list[float]:
    """Frequencies [Hz] where a stepped sweep jumps: the amplitude changes by more than ``factor``.

    Each jump is reported at the first frequency (in sweep order) that shows the new amplitude.
    Nonlinear resonances of a mesh with backlash jump up or down there (Section 5.2 of the paper);
    a linear resonance, however sharp on a fine grid, does not change by a factor per step.
    """
    if factor <= 1.0:
        raise ValueError(f"factor must be > 1 (got {factor})")
    a = np.asarray(amplitude, dtype=float)
    ratio = a[1:] / np.maximum(a[:-1], np.finfo(float).tiny)
    hits = np.nonzero((ratio > factor) | (ratio < 1.0 / factor))[0] + 1
    return [float(frequency[i]) for i in hits]
