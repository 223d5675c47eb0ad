"""The FMU cache: built FMUs, reused across commands, keyed on what they are made of.

Where: ``$GEAR_FMU_CACHE`` if set, else ``~/.cache/gear-fmu``. A cached FMU's file name carries the
pair's name, the runtime and a digest of its stiffness tables (which the physics in ``model/``
computes), the runtime's own source files, the package version and the FMI version. A change
to any of them — a new tooth model, a kernel fix — gives a new file, so a stale FMU is never
served; ``gear-fmu cache clear`` removes the old ones.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from gear_fmu.export.build import DEFAULT_TORQUE_RANGE, DEFAULT_TORQUES, build_fmu, fmu_tables
from gear_fmu.export.launcher import launcher_digest
from gear_fmu.export.paths import cache_dir
from gear_fmu.export.python_export import RUNTIME_MODULES

__all__ = ["CacheError", "cache_dir", "cached_fmu", "cache_entries", "clear_cache", "CacheEntry"]


class CacheError(OSError):
    """The cache folder cannot be used; the message names it and says what to do."""


def runtime_sources_digest(runtime: str, ports: str = "torque") -> str:
    """SHA-256 of the source files that make a runtime (slave, kernel and exit guard, or the C sources),
    with the variable table both are generated from; for the coupling layout, its own files."""
    if ports == "coupling":
        from gear_fmu.export.coupling_export import source_digest

        return hashlib.sha256((runtime + source_digest()).encode()).hexdigest()
    if runtime == "native":
        from gear_fmu.export.native_export import runtime_digest

        return runtime_digest()
    files = resources.files("gear_fmu.runtime")
    h = hashlib.sha256()
    for name in (*(f"{stem}.py" for stem in RUNTIME_MODULES), "kernel.py", "exit_guard.py"):
        h.update(name.encode() + b"\0" + files.joinpath(name).read_bytes())
    # the compiled kernel library (when a compiler is found) is built from the native sources
    native = resources.files("gear_fmu.native")
    from gear_fmu.export.native_sources import KERNEL_UNITS, MODEL_HEADERS

    for name in (*KERNEL_UNITS, *MODEL_HEADERS):
        h.update(name.encode() + b"\0" + native.joinpath(name).read_bytes())
    # the variable table's units are written into the slave at build time
    h.update(b"variables.py\0" + resources.files("gear_fmu.export").joinpath("variables.py").read_bytes())
    h.update(b"launcher\0" + launcher_digest().encode())  # binaries/linux64, which loads this Python
    return h.hexdigest()


def cache_key(tables: dict, runtime: str, fmi_version: int, ports: str = "torque") -> str:
    """The digest a cached FMU is filed under (16 hex digits)."""
    from gear_fmu import __version__
    from gear_fmu.export.table_format import json_tables

    plain, knots = json_tables(tables)  # the knots as their bytes: they do not go into JSON
    key = json.dumps(
        {
            "tables": plain,
            "knots": hashlib.sha256(np.ascontiguousarray(knots, dtype="<f8").tobytes()).hexdigest()
            if knots is not None
            else None,
            "runtime": runtime,
            "fmi": fmi_version,
            "version": __version__,
            "code": runtime_sources_digest(runtime, ports),
        },
        sort_keys=True,
    )
    return hashlib.sha256(key.encode()).hexdigest()[:16]


def cached_fmu(
    pair,
    torque_range=DEFAULT_TORQUE_RANGE,
    torques: int = DEFAULT_TORQUES,
    runtime: str = "python",
    fmi_version: int = 2,
    ports: str = "torque",
) -> Path:
    """The FMU of a pair, built once and then reused (see the module docstring for the key);
    ``ports`` the layout as ``build_fmu`` takes it.

    Raises
    ------
    CacheError
        The cache folder cannot be created or written.
    """
    tables = fmu_tables(pair, torque_range, torques)
    suffix = "" if runtime == "python" else f"-{runtime}-fmi{fmi_version}"
    suffix += "-coupling" if ports == "coupling" else ""
    folder = cache_dir()
    path = folder / f"{pair.name}{suffix}-{cache_key(tables, runtime, fmi_version, ports)}.fmu"
    if path.is_file():
        return path
    try:
        folder.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.touch()
    except OSError as exc:
        raise CacheError(
            f"the FMU cache {folder} is not writable ({exc.strerror or exc}); set GEAR_FMU_CACHE to a writable folder"
        ) from None
    try:
        build_fmu(
            pair, tmp, torque_range, torques, runtime=runtime, fmi_version=fmi_version, tables=tables, ports=ports
        )
        os.replace(tmp, path)  # atomic: parallel workers never see a half-written FMU
    finally:
        tmp.unlink(missing_ok=True)
    return path


@dataclass(frozen=True)
class CacheEntry:
    """One cached FMU."""

    path: Path
    size: int  # bytes


def cache_entries() -> list[CacheEntry]:
    """The cached FMUs, by name."""
    folder = cache_dir()
    if not folder.is_dir():
        return []
    return [CacheEntry(p, p.stat().st_size) for p in sorted(folder.glob("*.fmu")) if p.is_file()]


def clear_cache() -> int:
    """Remove every cached FMU (and leftovers of interrupted builds), the numba kernels compiled under
    ``kernels/`` and the C kernel libraries under ``kernel-libraries/``; returns how many files went."""
    folder = cache_dir()
    if not folder.is_dir():
        return 0
    trees = [folder / name for name in ("kernels", "kernel-libraries") if (folder / name).is_dir()]
    files = list(folder.glob("*.fmu")) + list(folder.glob("*.tmp"))
    for tree in trees:
        files += sorted((p for p in tree.rglob("*") if p.is_file()), reverse=True)
    removed = 0
    for p in files:
        try:
            p.unlink()
        except OSError as exc:
            raise CacheError(f"cannot remove {p} from the FMU cache ({exc.strerror or exc})") from None
        removed += 1
    for tree in trees:
        for d in sorted((d for d in tree.rglob("*") if d.is_dir()), reverse=True):
            d.rmdir()
        tree.rmdir()
    return removed
