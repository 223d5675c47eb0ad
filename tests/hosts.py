"""The strict C master of tests/c_host/strict_host.c, built for this machine, Windows and aarch64 Linux.

``Host`` compiles it once per platform and runs an FMU's binary through it: natively, under wine
(Windows) or under qemu-user (aarch64 Linux). A platform whose compiler or emulator is missing gives
None from ``host_for``, with the reason, so the tests can skip with it.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import fmpy
import numpy as np

from gear_fmu.export.native_export import find_compiler
from gear_fmu.export.variables import variables

SOURCE = Path(__file__).parent / "c_host" / "strict_host.c"
HEADERS = Path(fmpy.__file__).parent / "c-code"
WINE = next((p for p in ("/usr/lib/wine/wine64", shutil.which("wine64") or "", shutil.which("wine") or "")
             if p and os.path.isfile(p)), None)
QEMU = shutil.which("qemu-aarch64")
AARCH64_SYSROOT = "/usr/aarch64-linux-gnu"


@dataclass(frozen=True)
class Run:
    """What the strict master did: its exit status, what it printed and the outputs after each step."""

    returncode: int
    stdout: str
    outputs: np.ndarray  # (steps, len(vrs))

    @property
    def ok(self) -> bool:
        return self.returncode == 0 and self.stdout.startswith("ok ")


@dataclass(frozen=True)
class Host:
    """The strict master compiled for one platform, with the way to run it there."""

    platform: str
    executable: Path
    prefix: tuple[str, ...] = ()  # the emulator
    env: tuple[tuple[str, str], ...] = ()
    windows_paths: bool = False

    def path(self, p: Path | str) -> str:
        """A file's path as the host program sees it (wine maps the Unix root to drive Z:)."""
        p = str(Path(p).resolve())
        return "Z:" + p.replace("/", "\\") if self.windows_paths else p

    def run(self, library: Path, guid: str, rows: np.ndarray, vrs, *extra: str, folder: Path,
            env: dict | None = None) -> Run:
        """Run ``rows`` (h, pinion_torque, gear_speed per step) through ``library``; ``extra`` are
        strict_host's optional arguments (save, resume, parameters)."""
        inputs, outputs = folder / "inputs.bin", folder / f"outputs-{self.platform}.bin"
        np.ascontiguousarray(rows, dtype="<f8").tofile(inputs)
        outputs.unlink(missing_ok=True)
        extra = [self.path(a) if isinstance(a, Path) else a for a in extra]
        cmd = [*self.prefix, str(self.executable), self.path(library), guid, self.path(inputs), self.path(outputs),
               ",".join(str(v) for v in vrs), *extra]
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=600,
                              env={**os.environ, **dict(self.env), **(env or {})})
        values = np.fromfile(outputs, dtype="<f8") if outputs.is_file() else np.empty(0)
        return Run(done.returncode, done.stdout.strip() + done.stderr.strip()[-2000:],
                   values.reshape(-1, len(vrs)) if values.size else values.reshape(0, len(vrs)))


def _compile(cmd: list[str]) -> str | None:
    done = subprocess.run(cmd, capture_output=True, text=True)
    return None if done.returncode == 0 else done.stderr


def host_for(platform: str, folder: Path) -> tuple[Host | None, str]:
    """(the strict master for ``platform``, "") or (None, why it cannot run here)."""
    flags = ["-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", f"-I{HEADERS}"]
    if platform == "x86_64-linux":
        cc = find_compiler()
        if cc is None:
            return None, "no C compiler on this machine"
        exe = folder / "strict_host"
        error = _compile([cc, *flags, "-o", str(exe), str(SOURCE), "-ldl"])
        return (Host(platform, exe), "") if error is None else (None, error)
    if platform == "x86_64-windows":
        cc = shutil.which("x86_64-w64-mingw32-gcc")
        if cc is None or WINE is None:
            return None, "needs gcc-mingw-w64-x86-64 and wine64 (apt)"
        exe = folder / "strict_host.exe"
        error = _compile([cc, *flags, "-o", str(exe), str(SOURCE)])
        prefix = Path(tempfile.gettempdir()) / "gear-fmu-wineprefix"
        env = (("WINEDEBUG", "-all"), ("WINEPREFIX", str(prefix)), ("WINEDLLOVERRIDES", "mscoree,mshtml="))
        return (Host(platform, exe, (WINE,), env, windows_paths=True), "") if error is None else (None, error)
    if platform == "aarch64-linux":
        cc = shutil.which("aarch64-linux-gnu-gcc")
        if cc is None or QEMU is None or not os.path.isdir(AARCH64_SYSROOT):
            return None, "needs gcc-aarch64-linux-gnu, libc6-dev-arm64-cross and qemu-user (apt)"
        exe = folder / "strict_host-aarch64"
        error = _compile([cc, *flags, "-o", str(exe), str(SOURCE), "-ldl"])
        return (Host(platform, exe, (QEMU, "-L", AARCH64_SYSROOT)), "") if error is None else (None, error)
    return None, f"no strict host for {platform}"


def value_references(tables: dict, names) -> list[int]:
    """The value references of the FMU variables ``names``."""
    vrs = {v.name: v.value_reference for v in variables(tables)}
    return [vrs[n] for n in names]


def parameter_arguments(tables: dict, values: dict) -> list[str]:
    """strict_host's parameter arguments (r<vr>=<value>, i<vr>=<value>) for FMU variables by name."""
    out = []
    for var in variables(tables):
        if var.name in values:
            kind = "r" if var.type == "Real" else "i"
            out.append(f"{kind}{var.value_reference}={values[var.name]!r}")
    return out
