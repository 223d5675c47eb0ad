"""What every FMI entry point of the PythonFMU slave relies on: no exception reaches the host.

``never_raises`` wraps an entry point so that any exception is logged as an error and a fallback
value returned (PythonFMU turns an exception into fmi2Fatal and then releases its objects twice,
which kills the host later). Also here: the instance's life-cycle phases (the native runtime's
gm_phase), the refusal of a step with its FMI status, and a Real variable that declares its unit.

A template as slave.py is: ``gear_fmu.export.build`` copies it into each FMU under its own name.
"""

from __future__ import annotations

import functools
import sys

from pythonfmu import Real
from pythonfmu.enums import Fmi2Status

__all__ = [
    "never_raises",
    "zeros",
    "nothing",
    "refused",
    "drop_repeated_path",
    "StepRefused",
    "UnitReal",
    "INSTANTIATED",
    "INITIALIZATION",
    "STEPPING",
    "TERMINATED",
]


def never_raises(fallback):
    """Decorate an FMI entry point: an exception is logged as an error and ``fallback(self, *args)`` returned.

    PythonFMU turns any exception into fmi2Fatal and then releases its Python objects twice, which
    kills the host later; so no entry point of this slave lets one through.
    """

    def decorate(method):
        def failed(self, exc, args):
            self.log(f"{method.__name__} failed: {type(exc).__name__}: {exc}", Fmi2Status.error)
            return fallback(self, *args)

        # Wrappers of the exact arity for the per-step calls (no argument tuple to build each time).
        if method.__code__.co_argcount == 2:

            def guarded(self, a):
                try:
                    return method(self, a)
                except Exception as exc:  # noqa: BLE001 - the host process must survive any bug here
                    return failed(self, exc, (a,))
        elif method.__code__.co_argcount == 3:

            def guarded(self, a, b):  # type: ignore[misc]  # one arity per wrapped method
                try:
                    return method(self, a, b)
                except Exception as exc:  # noqa: BLE001
                    return failed(self, exc, (a, b))
        else:

            def guarded(self, *args):  # type: ignore[misc]
                try:
                    return method(self, *args)
                except Exception as exc:  # noqa: BLE001
                    return failed(self, exc, args)

        return functools.wraps(method)(guarded)

    return decorate


def zeros(self, vrs):
    return [0] * len(vrs)


def nothing(self, *args):
    return None


def refused(self, *args):
    return False


def drop_repeated_path(folder):
    """Keep one ``folder`` entry on ``sys.path``: PythonFMU 0.7.0 inserts the resources folder at
    every instantiation, so sys.path grew by one entry per instance."""
    if folder and sys.path.count(folder) > 1:
        first = sys.path.index(folder)
        sys.path[first + 1 :] = [p for p in sys.path[first + 1 :] if p != folder]


class StepRefused(Exception):
    """A communication step is refused; the message says why, ``status`` how (as the native runtime:
    Error for what no smaller step can take, Discard for a step the master may retry smaller)."""

    def __init__(self, message, status=Fmi2Status.error):
        super().__init__(message)
        self.status = status


# The life cycle of an instance, as the native runtime's gm_phase (gm_model.h).
INSTANTIATED, INITIALIZATION, STEPPING, TERMINATED = 0, 1, 2, 3


class UnitReal(Real):
    """A Real variable that also declares its unit (PythonFMU 0.7 has no unit attribute)."""

    def __init__(self, name, unit=None, **kwargs):
        super().__init__(name, **kwargs)
        self.unit = unit

    def to_xml(self):
        node = super().to_xml()
        if self.unit:
            node.find("Real").set("unit", self.unit)
        return node
