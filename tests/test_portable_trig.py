"""The kernel's portable cosine and sine (kernel.py's cos_sin, gearmesh.c's cos_sin).

They replace the C library's sin and cos so that every platform and both runtimes give the same
bits. Checked here: within 1 ulp of glibc's correctly rounded-in-practice sin and cos (an
independent implementation) over the kernel's whole argument range and near the multiples of pi/2
where the reduction cancels most; the identities cos^2 + sin^2 = 1 and the quadrant symmetries; and
bit-identity of the C version (through the kernel library), numba and the interpreted kernel.
"""

from __future__ import annotations

import ctypes
import math

import numpy as np
import pytest

from gear_fmu.export.build import fmu_tables
from gear_fmu.export.native_export import compile_kernel_library, find_compiler
from gear_fmu.runtime import kernel
from model import load_pair


def arguments() -> np.ndarray:
    rng = np.random.default_rng(2026)
    k = np.arange(1, 4000)
    return np.concatenate([
        rng.uniform(-math.pi / 4, math.pi / 4, 20_000),
        rng.uniform(0, 2 * math.pi, 20_000),  # a call's starting phases
        rng.uniform(-1.6e6, 1.6e6, 20_000),  # up to the kernel's largest phase
        k * (math.pi / 2), k * (math.pi / 2) + 1e-9, -k * (math.pi / 2),  # cancellation in the reduction
        [0.0, -0.0, 1e-300, 5e-324, math.pi / 4, 1.6e6],
    ])


def test_within_one_ulp_of_the_c_library():
    worst = 0.0
    for x in arguments():
        c, s = kernel.cos_sin(float(x))
        for ours, ref in ((c, math.cos(x)), (s, math.sin(x))):
            worst = max(worst, abs(ours - ref) / math.ulp(ref) if ref != 0.0 else abs(ours) / 5e-324)
    assert worst <= 1.0


def test_identities():
    for x in arguments()[::7]:
        c, s = kernel.cos_sin(float(x))
        assert abs(c * c + s * s - 1.0) < 4e-16
        c2, s2 = kernel.cos_sin(float(-x))
        assert (c2, s2) == (c, -s)  # even and odd exactly: the reduction is symmetric


def test_outside_the_reduction_it_is_the_c_library_and_not_finite_is_nan():
    for x in (2e6, -3.1e7):
        assert kernel.cos_sin(x) == (math.cos(x), math.sin(x))
    for module in (kernel, kernel.interpreted()):
        for x in (math.inf, -math.inf, math.nan):
            assert all(math.isnan(v) for v in module.cos_sin(x))


@pytest.mark.skipif(find_compiler() is None, reason="no C compiler on this machine")
def test_c_numba_and_interpreted_give_the_same_bits(tmp_path):
    library = tmp_path / "kernel.so"
    compile_kernel_library(fmu_tables(load_pair("B-1.37"), torques=2), library)
    lib = ctypes.CDLL(str(library))
    lib.gk_cos_sin.argtypes = [ctypes.c_double, ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_double)]
    lib.gk_cos_sin.restype = None
    interpreted = kernel.interpreted()
    c_out, s_out = ctypes.c_double(), ctypes.c_double()
    xs = arguments()[::3]
    for x in xs:
        lib.gk_cos_sin(float(x), ctypes.byref(c_out), ctypes.byref(s_out))
        native = (c_out.value, s_out.value)
        assert kernel.cos_sin(float(x)) == native, x
        assert interpreted.cos_sin(float(x)) == native, x
