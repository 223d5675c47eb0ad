"""Keeps a PythonFMU 0.7.0 FMU from aborting its host process at exit.

PythonFMU 0.7.0's shared library keeps a global std::shared_ptr to its interpreter state and also
resets it from an __attribute__((destructor)) that runs after the C++ static destructor has freed
it: a use-after-free at process exit (or at dlclose) that corrupts the heap and aborts the process
in a few per cent of exits. Calling the library's exported finalizePythonInterpreter() first
leaves a null pointer for both to release, which is harmless; in a Python host the wrapper did not
initialise Python, so that call only drops the wrapper's reference. Each FMU library gets one hook,
registered with Python's atexit (which runs before the C-level exit handlers) and holding its own
handle on the library, so an early unload by the host cannot run the faulty destructor and the
hook never calls into an unloaded library.

This file is copied into the resources of every PythonFMU FMU gear-fmu builds (the mesh and the
companions), next to the slave, which calls :func:`hold_library_until_exit` once per instance.
"""

import atexit
import ctypes
import os
import sys

# Process-wide on purpose: it mirrors the library's own process-wide state.
_EXIT_HOOKS: dict = {}


def _library_path(resources, model_identifier):
    """The FMU's own shared library, next to its resources folder; None outside an extracted FMU."""
    folder, suffix = ("win64", ".dll") if sys.platform == "win32" else ("linux64", ".so")
    path = os.path.realpath(os.path.join(resources, os.pardir, "binaries", folder, model_identifier + suffix))
    return path if os.path.isfile(path) else None


def _finalize_at_exit(library):
    try:
        library.finalizePythonInterpreter()
    except (AttributeError, OSError):  # pragma: no cover - not a PythonFMU 0.7 library
        pass


def hold_library_until_exit(resources, model_identifier):
    """Register the exit hook of this FMU's library once; True when the library was found."""
    path = _library_path(resources, model_identifier)
    if path is None:
        return False
    if path not in _EXIT_HOOKS:
        try:
            library = ctypes.CDLL(path)  # our own reference: the library stays loaded until the hook ran
        except OSError:
            return False
        if not hasattr(library, "finalizePythonInterpreter"):
            return False
        _EXIT_HOOKS[path] = library
        atexit.register(_finalize_at_exit, library)
    return True
