"""Loading the slave's integrator kernel: the C library built into the FMU, or kernel.py.

Each instance loads its kernel from its own FMU's resources (``select_kernel``): the compiled
library (``gear_fmu/native/kernel_abi.c``) for this platform when the FMU has one, called through
ctypes (``CompiledKernel``, the same entry points and bits as kernel.py); else kernel.py, compiled
with numba and its machine code cached on disk across processes (``load_kernel``), or interpreted
where numba is missing. Only the standard library is needed.

This file is a template as slave.py is: ``gear_fmu.export.build`` copies it into each FMU under a
name of the FMU's own.
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import importlib.util
import os
import platform
import sys
import tempfile

__all__ = ["CompiledKernel", "load_compiled_kernel", "load_kernel", "platform_tuple", "select_kernel"]


def _kernel_cache_roots():
    """Folders to keep the compiled kernel in, in order: $GEAR_FMU_KERNEL_CACHE, then
    $GEAR_FMU_CACHE/kernels (or ~/.cache/gear-fmu/kernels), then the temporary folder."""
    explicit = os.environ.get("GEAR_FMU_KERNEL_CACHE")
    if explicit:
        yield explicit
    base = os.environ.get("GEAR_FMU_CACHE") or os.path.join(os.path.expanduser("~"), ".cache", "gear-fmu")
    yield os.path.join(base, "kernels")
    uid = os.getuid() if hasattr(os, "getuid") else "user"
    yield os.path.join(tempfile.gettempdir(), f"gear-fmu-kernels-{uid}")


def _import_kernel(path, name, cache, interpreted=False):
    """Import the kernel source at ``path`` as module ``name`` (once per process), numba-cached if
    ``cache``, or as plain Python without importing numba if ``interpreted``."""
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    module.__dict__["_CACHE"] = cache
    module.__dict__["_INTERPRETED"] = interpreted
    spec.loader.exec_module(module)
    sys.modules[name] = module
    return module


def load_kernel(path):
    """The integrator kernel, with its numba machine code cached on disk across processes.

    numba keys its cache on the source file's path and time stamp, and an FMU is unpacked to a new
    folder by most hosts; so the source is copied once to a folder named by its SHA-256 (see
    ``_kernel_cache_roots``) and imported from there with ``cache=True``. The first process
    compiles (about 1 s) and writes the cache; every later one loads it. Where no folder is
    writable, or numba is missing, the kernel is imported in place without a disk cache (compiled
    in each process, or interpreted): slower to start, the same results.
    """
    source, digest = _kernel_source(path)
    name = f"gear_fmu_kernel_{digest}"
    if name in sys.modules:  # loaded already in this process
        return sys.modules[name]
    if importlib.util.find_spec("numba") is None:
        return _import_kernel(path, name, False)
    for root in _kernel_cache_roots():
        folder = os.path.join(root, digest)
        target = os.path.join(folder, f"{name}.py")
        try:
            os.makedirs(os.path.join(folder, "__pycache__"), exist_ok=True)
            if not os.path.isfile(target):
                part = f"{target}.{os.getpid()}.part"
                with open(part, "wb") as fh:
                    fh.write(source)
                os.replace(part, target)
            probe = os.path.join(folder, "__pycache__", f".probe-{os.getpid()}")
            with open(probe, "wb"):
                pass
            os.remove(probe)
        except OSError:
            continue  # not writable: the next folder
        return _import_kernel(target, name, True)
    return _import_kernel(path, name, False)


class _Binding(ctypes.Structure):
    """kernel_abi.c's gk_binding: one instance's arrays for gk_bound_advance."""

    _fields_ = [
        ("state", ctypes.c_void_p),
        ("coef", ctypes.c_void_p),
        ("p", ctypes.c_void_p),
        ("harmonics", ctypes.c_longlong),
        ("knots", ctypes.c_void_p),
    ]


class CompiledKernel:
    """kernel.py's entry points from the C library built into the FMU (gear_fmu/native/kernel_abi.c).

    The same algorithm, operation for operation (tests/test_kernel_library.py compares them bit for bit);
    calling it needs ctypes only, so a process starts without importing numba or compiling.
    ``interpolate_compiled`` reads the tables compiled into the library (the FMU's own tables).
    """

    def __init__(self, library, twin):
        self.library = library
        for name, value in vars(twin).items():  # the layout constants and the plain helpers
            if name.isupper() or name in ("new_state", "new_params", "contact_state", "bracket"):
                setattr(self, name, value)
        self.__name__ = f"{twin.__name__} (compiled library)"
        vp, i, d = ctypes.c_void_p, ctypes.c_int, ctypes.c_double
        self._advance = self._function("gk_advance", i, [vp, vp, i, vp, vp, d])
        self._bound_advance = self._function("gk_bound_advance", i, [vp, d])
        self._outputs = self._function("gk_outputs", None, [vp, vp, i, vp, vp])
        self._stiffness = self._function("gk_stiffness", d, [vp, i, d])
        self._unloaded_error = self._function("gk_unloaded_error", None, [vp, i, d, vp, vp])
        self._mesh_at = self._function("gk_mesh_at", None, [vp, i, vp, vp, d, vp])
        self._pair = (ctypes.c_double * 3)()
        self._interpolate = self._function("gk_interpolate", i, [i, d, vp])
        self._sweep = self._function("gk_sweep_point", i, [vp, vp, i, vp, vp, d, i, i, i, vp, vp])
        sizes = (ctypes.c_int * 4)()
        self._function("gk_layout", i, [vp])(ctypes.addressof(sizes))
        self.state_size, self.param_size, self.table_harmonics, self.torque_points = list(sizes)
        if (self.state_size, self.param_size) != (twin.STATE_SIZE, twin.PARAM_SIZE):
            raise OSError("the compiled kernel has another state layout than kernel.py")

    def _function(self, name, result, arguments):
        fn = getattr(self.library, name)
        fn.restype, fn.argtypes = result, arguments
        return fn

    def advance(self, state, coef, harmonics, p, knots, duration):
        return self._advance(state.ctypes.data, coef.ctypes.data, harmonics, p.ctypes.data, knots.ctypes.data, duration)

    def bind(self, state, coef, harmonics, p, knots):
        """advance(duration) on these arrays, their addresses taken once into a gk_binding (valid
        while the arrays live; the returned callable holds the binding and the arrays)."""
        binding = _Binding(state.ctypes.data, coef.ctypes.data, p.ctypes.data, harmonics, knots.ctypes.data)
        step = functools.partial(self._bound_advance, ctypes.addressof(binding))
        step.keep = (binding, state, coef, p, knots)
        return step

    def outputs(self, state, coef, harmonics, p, knots):
        self._outputs(state.ctypes.data, coef.ctypes.data, harmonics, p.ctypes.data, knots.ctypes.data)

    def mesh_at(self, coef, harmonics, p, knots, x):
        out = self._pair
        self._mesh_at(coef.ctypes.data, harmonics, p.ctypes.data, knots.ctypes.data, x, ctypes.addressof(out))
        return out[0], out[1], out[2]

    def stiffness(self, coef, harmonics, x):
        return self._stiffness(coef.ctypes.data, harmonics, x)

    def unloaded_error(self, coef, harmonics, x):
        pair = self._pair
        self._unloaded_error(coef.ctypes.data, harmonics, x, ctypes.addressof(pair), ctypes.addressof(pair) + 8)
        return pair[0], pair[1]

    def interpolate_compiled(self, etc, value, out):
        return self._interpolate(1 if etc else 0, value, out.ctypes.data)

    def sweep_point(
        self, state, coef, harmonics, p, knots, period, transient_cycles, samples_per_cycle, q_out, contact_out
    ):
        return self._sweep(
            state.ctypes.data,
            coef.ctypes.data,
            harmonics,
            p.ctypes.data,
            knots.ctypes.data,
            period,
            transient_cycles,
            samples_per_cycle,
            len(q_out),
            q_out.ctypes.data,
            contact_out.ctypes.data,
        )


def load_compiled_kernel(library_path, kernel_path):
    """The C kernel library next to the slave as a kernel, or None when it does not load here
    (another platform, or no library built): the caller then uses kernel.py."""
    if not library_path or not os.path.isfile(library_path):
        return None
    try:
        twin = _import_kernel(
            kernel_path, f"gear_fmu_kernel_{_kernel_source(kernel_path)[1]}_interpreted", False, interpreted=True
        )
        return CompiledKernel(ctypes.CDLL(library_path), twin)
    except (OSError, AttributeError):
        return None


def _kernel_source(path):
    """The kernel source at ``path`` and the first 16 hex digits of its SHA-256 (its cache and module name)."""
    with open(path, "rb") as fh:
        source = fh.read()
    return source, hashlib.sha256(source).hexdigest()[:16]


def platform_tuple():
    """This process's FMI 3.0 platform tuple (x86_64-linux, x86_64-windows, aarch64-darwin, ...)."""
    machine = platform.machine().lower()
    arch = {"amd64": "x86_64", "arm64": "aarch64"}.get(machine, machine)
    system = {"win32": "windows", "darwin": "darwin"}.get(
        sys.platform, "linux" if sys.platform.startswith("linux") else sys.platform
    )
    return f"{arch}-{system}"


def select_kernel(folder, kernel_file, libraries):
    """The kernel of an FMU whose run-time files are in ``folder``: the compiled library that
    ``libraries`` ({platform tuple: path relative to folder}) names for this platform when it loads,
    else ``kernel_file`` (kernel.py under the FMU's name for it) through ``load_kernel``."""
    source = os.path.join(folder, kernel_file)
    library = libraries.get(platform_tuple(), "")
    return load_compiled_kernel(library and os.path.join(folder, *library.split("/")), source) or load_kernel(source)
