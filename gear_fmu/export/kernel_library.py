"""The integrator kernel compiled for one set of tables, for the in-process paths.

The direct sweeps, the continuation and the studies run the FMU's slave class in this process
(:class:`gear_fmu.analysis.steppers.DirectStepper`). Its kernel was kernel.py compiled by numba,
which takes 18 s on a machine's first run. Where a C compiler is found, they now run the same C
library that a Python FMU carries (``gear_fmu/native/kernel_abi.c`` with the pair's tables,
bit-identical to kernel.py, ``tests/test_kernel_library.py``), compiled once per tables in under
a second and kept in the cache folder (``$GEAR_FMU_CACHE/kernel-libraries``); without a compiler,
or where the library cannot be built or kept, numba's kernel as before.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

from gear_fmu.export.paths import cache_dir

__all__ = ["in_process_kernel_library"]


def in_process_kernel_library(tables: dict) -> Path | None:
    """The kernel library for ``tables`` (``gear_fmu.export.build.fmu_tables``) on this machine, compiled
    into the cache on first use; None where no C compiler is found, or the library cannot be built
    or written (the caller then uses kernel.py, with the same results)."""
    from gear_fmu.export.compiler import NativeBuildError, find_compiler
    from gear_fmu.export.native_export import compile_kernel_library, kernel_sources
    from gear_fmu.export.platforms import TARGETS, host_platform

    if find_compiler() is None:
        return None
    digest = hashlib.sha256()
    for name, data in sorted(kernel_sources(tables).items()):  # the sources with this pair's tables
        digest.update(name.encode() + b"\0" + data + b"\0")
    platform = host_platform()
    folder = cache_dir() / "kernel-libraries" / platform / digest.hexdigest()[:24]
    target = folder / f"gear_fmu_kernel{TARGETS[platform].extension}"
    if target.is_file():
        return target
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=folder, prefix=".build-") as scratch:
            built = Path(scratch) / target.name
            compile_kernel_library(tables, built)
            os.replace(built, target)  # whole or not at all, for a process compiling the same at once
    except (OSError, NativeBuildError):
        return None
    return target
