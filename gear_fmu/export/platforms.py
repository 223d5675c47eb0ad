"""Target platforms of the native binaries and their cross toolchains.

A native FMU (and the Python FMU's compiled kernel library) can carry binaries for several
platforms, named by their FMI 3.0 platform tuples:

=================  ==============  ==============================================================
tuple              FMI 2.0 folder  toolchain (all from the package registries)
=================  ==============  ==============================================================
x86_64-linux       linux64         the system C compiler ($CC, cc, gcc, clang) on an x86_64 Linux
aarch64-linux      (none)          gcc-aarch64-linux-gnu (apt), glibc symbols <= 2.17
x86_64-windows     win64           gcc-mingw-w64-x86-64 (apt), static libgcc: imports KERNEL32 and
                                   msvcrt only
x86_64-darwin      darwin64        ziglang (PyPI, the ``cross`` extra), macOS >= 10.13
aarch64-darwin     darwin64        ziglang, macOS >= 11.0, ad-hoc signed by zig's linker
=================  ==============  ==============================================================

FMI 2.0 has no folder name for aarch64 Linux, and its ``darwin64`` folder holds one binary for both
Mac architectures: a universal (fat) Mach-O file, written here by :func:`universal_binary`.

Every target compiles with ``-ffp-contract=off``: without it the compilers fuse multiplies and adds
(FMA) on aarch64 and the trajectory moves by about 2e-14 relative.
"""

from __future__ import annotations

import os
import platform as _platform
import shutil
import struct
import subprocess
import sys
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from gear_fmu.export.compiler import CompilerNotFoundError, NativeBuildError

__all__ = [
    "PLATFORMS",
    "FMI2_FOLDERS",
    "Target",
    "TARGETS",
    "ToolchainMissingError",
    "host_platform",
    "parse_platforms",
    "binary_folders",
    "require_toolchains",
    "compile_shared_library",
    "universal_binary",
    "COMMON_FLAGS",
]

PLATFORMS = ("x86_64-linux", "aarch64-linux", "x86_64-windows", "x86_64-darwin", "aarch64-darwin")
FMI2_FOLDERS = {
    "x86_64-linux": "linux64",
    "x86_64-windows": "win64",
    "x86_64-darwin": "darwin64",
    "aarch64-darwin": "darwin64",
}
# Warnings and strictness as before; -ffp-contract=off on every target (no FMA: the same bits).
COMMON_FLAGS = ("-std=c99", "-O2", "-fvisibility=hidden", "-ffp-contract=off", "-Wall", "-Wextra", "-pedantic")
MACOS_MINIMUM = {"x86_64-darwin": "10.13", "aarch64-darwin": "11.0"}


class ToolchainMissingError(CompilerNotFoundError):
    """The compiler for a requested platform is not installed; the message names the package."""


@dataclass(frozen=True)
class Target:
    """One platform: its tuple, the shared-library extension and how to install its compiler."""

    platform: str
    extension: str
    install: str

    @property
    def fmi2_folder(self) -> str | None:
        return FMI2_FOLDERS.get(self.platform)


TARGETS = {
    "x86_64-linux": Target("x86_64-linux", ".so", "apt-get install gcc (an x86_64 Linux C compiler)"),
    "aarch64-linux": Target("aarch64-linux", ".so", "apt-get install gcc-aarch64-linux-gnu libc6-dev-arm64-cross"),
    "x86_64-windows": Target("x86_64-windows", ".dll", "apt-get install gcc-mingw-w64-x86-64"),
    "x86_64-darwin": Target("x86_64-darwin", ".dylib", "pip install 'gear-fmu[cross]' (ziglang)"),
    "aarch64-darwin": Target("aarch64-darwin", ".dylib", "pip install 'gear-fmu[cross]' (ziglang)"),
}


def host_platform() -> str:
    """The FMI 3.0 platform tuple of this machine (``x86_64-linux`` here)."""
    machine = _platform.machine().lower()
    arch = {"amd64": "x86_64", "x86_64": "x86_64", "arm64": "aarch64", "aarch64": "aarch64"}.get(machine, machine)
    system = {"win32": "windows", "darwin": "darwin"}.get(
        sys.platform, "linux" if sys.platform.startswith("linux") else sys.platform
    )
    return f"{arch}-{system}"


def parse_platforms(value: str | Sequence[str] | None, fmi_version: int) -> tuple[str, ...]:
    """The platform tuples asked for, in the order of ``PLATFORMS``.

    ``value`` is None (the build machine's platform alone), ``"all"``, a comma-separated string or
    a sequence of tuples. For FMI 2.0, ``all`` means the platforms FMI 2.0 can name (all but
    aarch64-linux), and aarch64-linux asked for by name is an error.

    Raises
    ------
    ValueError
        For an unknown tuple, an empty list, or aarch64-linux with FMI 2.0; the message lists the
        allowed values.
    """
    if value is None:
        return (host_platform(),)
    items = [v.strip() for v in (value.split(",") if isinstance(value, str) else value)]
    items = [v for v in items if v]
    if not items:
        raise ValueError(f"--platforms needs at least one of {', '.join(PLATFORMS)} or 'all'")
    if items == ["all"]:
        return tuple(p for p in PLATFORMS if fmi_version == 3 or p in FMI2_FOLDERS)
    unknown = [v for v in items if v not in PLATFORMS]
    if unknown:
        raise ValueError(f"--platforms: unknown platform {unknown[0]!r}; choose from {', '.join(PLATFORMS)}, or 'all'")
    if fmi_version == 2 and "aarch64-linux" in items:
        raise ValueError(
            "--platforms: FMI 2.0 has no binary folder name for aarch64-linux (only linux64, win64 and "
            "darwin64); build it with --fmi 3"
        )
    return tuple(p for p in PLATFORMS if p in items)


def binary_folders(platforms: Iterable[str], fmi_version: int) -> dict[str, tuple[str, ...]]:
    """``binaries/`` folder -> the platforms whose code it holds (two for FMI 2.0's darwin64)."""
    out: dict[str, list[str]] = {}
    for p in platforms:
        folder = p if fmi_version == 3 else FMI2_FOLDERS[p]
        out.setdefault(folder, []).append(p)
    return {k: tuple(v) for k, v in out.items()}


def _zig() -> list[str]:
    try:
        import ziglang  # noqa: F401  (the package only ships the zig executable)
    except ImportError:
        return []
    return [sys.executable, "-m", "ziglang", "cc"]


def _compiler(platform: str) -> list[str]:
    """The compiler command for ``platform``; raises ToolchainMissingError naming the package."""
    host = host_platform()
    if platform == host and not platform.endswith("darwin"):
        from gear_fmu.export.compiler import find_compiler

        found = find_compiler()
        if found:
            return [found]
    elif platform == "aarch64-linux":
        found = shutil.which("aarch64-linux-gnu-gcc")
        if found:
            return [found]
    elif platform == "x86_64-windows":
        found = shutil.which("x86_64-w64-mingw32-gcc")
        if found:
            return [found]
    elif platform.endswith("darwin"):
        zig = _zig()
        if zig:
            return [*zig, "-target", f"{platform.split('-')[0]}-macos.{MACOS_MINIMUM[platform]}"]
    elif platform == "x86_64-linux":
        raise ToolchainMissingError(f"no compiler for x86_64-linux on this {host} machine; build on x86_64 Linux")
    raise ToolchainMissingError(f"no compiler for {platform}: {TARGETS[platform].install}")


def require_toolchains(platforms: Iterable[str]) -> None:
    """Raise ToolchainMissingError for the first of ``platforms`` whose compiler is missing."""
    for platform in platforms:
        _compiler(platform)


def _flags(platform: str, name: str) -> list[str]:
    if platform == "x86_64-windows":
        return [*COMMON_FLAGS, "-shared", "-static-libgcc"]
    if platform.endswith("darwin"):
        return [*COMMON_FLAGS, "-fPIC", "-shared", f"-Wl,-install_name,@rpath/{name}"]
    return [*COMMON_FLAGS, "-fPIC", "-shared"]


def compile_shared_library(
    sources: Mapping[str, bytes],
    units: Sequence[str],
    platform: str,
    output: Path,
    name: str,
    compiler: str | None = None,
    libraries: Sequence[str] = (),
) -> None:
    """Compile the translation ``units`` of ``sources`` (file name -> bytes) into the shared library
    ``output`` for ``platform``; ``name`` is the library's file name as shipped (macOS install name).
    ``compiler`` overrides the C compiler of this machine's own platform; ``libraries`` are extra
    link options (``-ldl``).

    Raises
    ------
    ToolchainMissingError
        When the platform's compiler is not installed (one line naming the package).
    RuntimeError
        When the compiler fails (its message included).
    """
    command = [compiler] if compiler and platform == host_platform() else _compiler(platform)
    with tempfile.TemporaryDirectory(prefix="gear_fmu_cc_") as tmp:
        for file, data in sources.items():
            (Path(tmp) / file).write_bytes(data)
        cmd = [*command, *_flags(platform, name), "-I.", "-o", "binary" + TARGETS[platform].extension, *units]
        if not platform.endswith("darwin"):
            cmd.append("-lm")  # in libSystem on macOS
        cmd.extend(libraries)
        env = dict(os.environ)
        if platform.endswith("darwin"):
            env.setdefault("ZIG_GLOBAL_CACHE_DIR", str(_zig_cache()))
            env.setdefault("ZIG_LOCAL_CACHE_DIR", str(Path(tmp) / "zig-local"))
        done = subprocess.run(cmd, cwd=tmp, capture_output=True, text=True, env=env)
        if done.returncode != 0:
            raise NativeBuildError(f"the C compiler for {platform} failed ({' '.join(cmd)}):\n{done.stderr.strip()}")
        output.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(Path(tmp) / ("binary" + TARGETS[platform].extension), output)


def _zig_cache() -> Path:
    """zig's compiler cache: under the gear-fmu cache when writable, else the temporary folder."""
    from gear_fmu.export.paths import cache_dir

    try:
        folder = cache_dir() / "zig"
        folder.mkdir(parents=True, exist_ok=True)
        return folder
    except OSError:
        return Path(tempfile.gettempdir()) / "gear_fmu_zig"


# Mach-O CPU types (mach/machine.h) and the alignment lipo gives each slice (2^12 x86_64, 2^14 arm64).
_MACHO_CPU = {0x01000007: ("x86_64", 12), 0x0100000C: ("arm64", 14)}


def universal_binary(slices: Sequence[bytes]) -> bytes:
    """A universal (fat) Mach-O file holding the thin Mach-O ``slices`` (``lipo -create``).

    Layout (mach-o/fat.h, big-endian): magic 0xCAFEBABE, the number of slices, then per slice its
    cputype, cpusubtype, file offset, size and alignment (a power of two), each slice at an offset
    that is a multiple of its alignment.
    """
    thin = []
    for data in slices:
        magic, cputype, cpusubtype = struct.unpack_from("<III", data)
        if magic != 0xFEEDFACF or cputype not in _MACHO_CPU:
            raise ValueError("universal_binary takes 64-bit x86_64 or arm64 Mach-O files")
        thin.append((cputype, cpusubtype, data))
    thin.sort(key=lambda s: s[0])
    header = struct.pack(">II", 0xCAFEBABE, len(thin))
    offset = len(header) + 20 * len(thin)
    entries, body = [], b""
    for cputype, cpusubtype, data in thin:
        align = _MACHO_CPU[cputype][1]
        start = -(-offset // (1 << align)) * (1 << align)
        body += b"\0" * (start - offset) + data
        entries.append(struct.pack(">IIIII", cputype, cpusubtype, start, len(data), align))
        offset = start + len(data)
    return header + b"".join(entries) + body
