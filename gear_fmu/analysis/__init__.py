"""Driving one mesh FMU: stepped sweeps (``sweep``, on the ``steppers``), the whole frequency response
by continuation of periodic orbits (``response``), parameter studies on any executor (``study``),
and the harmonics of a sampled response (``harmonics``)."""
