"""The Python runtime's launcher: the C library a host loads for a PythonFMU FMU on Linux.

PythonFMU 0.7.0's library expects the host process to hold a Python interpreter already, so it
does not load in a C host (``undefined symbol: _Py_NoneStruct``), and it crashes on two of the
three file-URI forms FMI 2.0.5 allows. ``gear_fmu/native/launcher.c`` takes its place as
``binaries/linux64/<modelIdentifier>.so``: it loads the libpython of the Python that built the FMU
when the host has none, checks the GUID and the resource folder, turns the slave's error logs into
``fmi2Error`` and forwards every call to PythonFMU's library, shipped next to it as
:data:`INNER_LIBRARY`. See the C file for the details.
"""

from __future__ import annotations

import site
import sys
import sysconfig
import tempfile
import zipfile
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

__all__ = [
    "INNER_LIBRARY",
    "LauncherResult",
    "CompiledLauncher",
    "add_launcher",
    "compile_launcher",
    "launcher_digest",
    "libpython_path",
]

INNER_LIBRARY = "pythonfmu-export.so"  # PythonFMU's own library, next to the launcher in binaries/linux64
HEADERS = ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h")


@dataclass(frozen=True)
class LauncherResult:
    """What ``add_launcher`` did: whether the launcher went in, and the one line to tell the user."""

    added: bool
    note: str


def libpython_path() -> Path | None:
    """The shared libpython of this interpreter [file], or None when it was built without one."""
    if not sysconfig.get_config_var("Py_ENABLE_SHARED"):
        return None
    name = sysconfig.get_config_var("INSTSONAME") or sysconfig.get_config_var("LDLIBRARY")
    folder = sysconfig.get_config_var("LIBDIR")
    if not name or not folder:
        return None
    path = Path(folder) / name
    return path if path.is_file() else None


def launcher_digest() -> str:
    """SHA-256 of what makes the launcher of an FMU built here: its C source, this module and the
    interpreter it loads (a cached FMU built by another Python is not reused)."""
    import hashlib

    h = hashlib.sha256(resources.files("gear_fmu.native").joinpath("launcher.c").read_bytes())
    h.update(Path(__file__).read_bytes())
    h.update(sys.executable.encode())
    return h.hexdigest()


def _c_string(text: str) -> str:
    """``text`` as a C string literal (printable ASCII kept, everything else escaped in octal)."""
    out = []
    for byte in text.encode("utf-8"):
        char = chr(byte)
        if char in '"\\':
            out.append("\\" + char)
        elif 32 <= byte < 127 and char != "?":  # '?' escaped: no trigraphs
            out.append(char)
        else:
            out.append(f"\\{byte:03o}")
    return '"' + "".join(out) + '"'


def _site_script() -> str:
    """The Python lines the launcher runs after starting the interpreter: this environment's
    site-packages (and their .pth files) on ``sys.path``, so the slave imports numpy from the
    environment that built the FMU."""
    folders = [*site.getsitepackages(), site.getusersitepackages()]
    return "import site\nfor d in " + repr([str(Path(f)) for f in folders]) + ":\n    site.addsitedir(d)\n"


def config_header(guid: str, libpython: Path) -> str:
    """``launcher_config.h``: the GUID and the interpreter the launcher loads."""
    return (
        "/* launcher_config.h - written by gear-fmu build for one FMU */\n"
        f"#define LAUNCHER_GUID {_c_string(guid)}\n"
        f"#define LAUNCHER_INNER_LIBRARY {_c_string(INNER_LIBRARY)}\n"
        f"#define LAUNCHER_LIBPYTHON {_c_string(str(libpython))}\n"
        f"#define LAUNCHER_PYTHON {_c_string(sys.executable)}\n"
        f"#define LAUNCHER_SITE_SCRIPT {_c_string(_site_script())}\n"
    )


@dataclass(frozen=True)
class CompiledLauncher:
    """The launcher compiled for one FMU (``compile_launcher``): its binary, or None with the reason
    in ``note`` where it could not be made."""

    binary: bytes | None
    note: str


_BARE = "PythonFMU's library alone: it loads only in a Python host or with libpython preloaded (LD_PRELOAD)"


def compile_launcher(guid: str, model_identifier: str) -> CompiledLauncher:
    """The launcher of the FMU ``model_identifier`` with GUID ``guid``, compiled here, for x86_64
    Linux, with this interpreter's libpython and environment built in. Where that cannot be done
    (another machine, no C compiler, a Python without a shared libpython) there is no binary, and
    the note says what a non-Python host then lacks."""
    from gear_fmu.export.compiler import NativeBuildError, find_compiler
    from gear_fmu.export.native_export import standard_header
    from gear_fmu.export.platforms import compile_shared_library, host_platform

    if host_platform() != "x86_64-linux":
        return CompiledLauncher(None, f"linux64: {_BARE} (the launcher is compiled on x86_64 Linux only)")
    libpython = libpython_path()
    if libpython is None:
        return CompiledLauncher(None, f"linux64: {_BARE} (this Python has no shared libpython to load)")
    if find_compiler() is None:
        return CompiledLauncher(None, f"linux64: {_BARE} (no C compiler found for the launcher)")
    native = resources.files("gear_fmu.native")
    sources = {name: standard_header(name) for name in HEADERS}
    sources["launcher.c"] = native.joinpath("launcher.c").read_bytes()
    sources["launcher_config.h"] = config_header(guid, libpython).encode()
    with tempfile.TemporaryDirectory(prefix="gear_fmu_launcher_") as tmp:
        binary = Path(tmp) / "launcher.so"
        try:
            compile_shared_library(
                sources,
                ("launcher.c",),
                "x86_64-linux",
                binary,
                f"{model_identifier}.so",
                libraries=("-ldl", "-pthread"),
            )
        except NativeBuildError as exc:
            return CompiledLauncher(None, f"linux64: {_BARE} (the launcher did not compile: {exc})")
        return CompiledLauncher(
            binary.read_bytes(),
            f"linux64: gear-fmu's launcher, which loads {libpython} itself when the host has no Python",
        )


def add_launcher(fmu: Path, compiled: CompiledLauncher | None = None) -> LauncherResult:
    """Put the launcher in front of PythonFMU's Linux library in the FMU at ``fmu`` (rewritten in place):
    ``compiled``, or the one ``compile_launcher`` makes for the FMU's GUID and model identifier.
    Where there is none the FMU keeps PythonFMU's library alone, and the note says so."""
    from fmpy import read_model_description

    description = read_model_description(str(fmu))
    model_identifier = description.coSimulation.modelIdentifier
    compiled = compiled or compile_launcher(description.guid, model_identifier)
    if compiled.binary is None:
        return LauncherResult(False, compiled.note)
    library = f"binaries/linux64/{model_identifier}.so"
    with zipfile.ZipFile(fmu) as z:
        members = {info.filename: (info, z.read(info)) for info in z.infolist()}
    if library not in members:
        raise RuntimeError(f"the FMU lacks {library}")
    info, inner = members.pop(library)
    rewritten = fmu.with_name(fmu.name + ".part")
    with zipfile.ZipFile(rewritten, "w", zipfile.ZIP_DEFLATED) as z:
        for item, data in members.values():
            z.writestr(item, data)
        z.writestr(_like(info, f"binaries/linux64/{INNER_LIBRARY}"), inner)
        z.writestr(_like(info, library), compiled.binary)
    rewritten.replace(fmu)
    return LauncherResult(True, compiled.note)


def _like(info: zipfile.ZipInfo, name: str) -> zipfile.ZipInfo:
    """A zip entry named ``name`` with ``info``'s date and permissions."""
    out = zipfile.ZipInfo(name, date_time=info.date_time)
    out.compress_type = zipfile.ZIP_DEFLATED
    out.external_attr = info.external_attr or (0o755 << 16)
    return out
