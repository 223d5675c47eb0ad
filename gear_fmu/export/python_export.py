"""The Python runtime's FMU: the PythonFMU slave with a pair's tables, built by PythonFMU.

``build_python_fmu`` copies the slave's modules (``gear_fmu/runtime``, ``RUNTIME_MODULES``) into an
FMU under names of the FMU's own, writes the build's literals into them (``runtime_sources``), adds
the tables, the compiled kernel library of each platform asked for, and the launcher that lets the
FMU load in a host without Python (``gear_fmu.export.launcher``). ``gear_fmu.export.build.build_fmu``
is the entry point; this module knows nothing of pairs.
"""

from __future__ import annotations

import json
import re
import shutil
import sys
import tempfile
import warnings
import zipfile
from concurrent.futures import ThreadPoolExecutor
from importlib import resources
from pathlib import Path

import numpy as np

from gear_fmu.export.launcher import add_launcher, compile_launcher
from gear_fmu.export.table_format import json_tables
from gear_fmu.export.variables import DEPENDENCIES, UNITS, slave_rows

__all__ = [
    "EXIT_GUARD",
    "RUNTIME_MODULES",
    "build_python_fmu",
    "entry_module",
    "installed_builder",
    "runtime_sources",
    "substitute",
    "write_tables",
]

# The exit guard's module name inside an FMU: the same code in every FMU, so one shared name is right.
EXIT_GUARD = "pythonfmu_exit_guard"

# The PythonFMU slave's modules (gear_fmu/runtime), copied into each FMU as f"{module_name}_{stem}.py"
# (the kernel as f"{module_name}_kernel.py"): an FMU's Python code never imports gear_fmu, and two FMUs
# of different builds in one process never share a module.
RUNTIME_MODULES = ("slave", "slave_variables", "slave_state", "slave_stepping", "kernel_loader", "fmi_support")
_RUNTIME_IMPORT = re.compile(r"^(\s*)from gear_fmu\.runtime\.(\w+) import (.*)  # @runtime-import$", re.M)
_PACKAGE_IMPORT = re.compile(r"^\s*(from|import) (gear_fmu|model)\b", re.M)


def runtime_sources(tables: dict, module_name: str, model_name: str) -> dict[str, str]:
    """The Python files of one PythonFMU FMU, {file name: source}: the runtime's modules under the
    FMU's names, with the build's literals written in (the kernel file, the tables'
    file, the variable table, units and dependencies, the class name), the kernel and the exit guard.

    Each marked line of a template (``# @...``) must be there exactly once (``substitute``), and
    no line may import gear_fmu or model afterwards: the FMU runs without them."""
    files = resources.files("gear_fmu.runtime")
    read = {stem: files.joinpath(f"{stem}.py").read_text(encoding="utf-8") for stem in RUNTIME_MODULES}
    own = {stem: _RUNTIME_IMPORT.sub(rf"\1from {module_name}_\2 import \3", text) for stem, text in read.items()}
    slave = own["slave"]
    slave = substitute(slave, 'KERNEL_FILE = "kernel.py"  # @kernel-file', f'KERNEL_FILE = "{module_name}_kernel.py"')
    slave = substitute(
        slave,
        "from gear_fmu.runtime.exit_guard import hold_library_until_exit  # @exit-guard-import",
        f"from {EXIT_GUARD} import hold_library_until_exit",
    )
    slave = substitute(
        slave, 'TABLES_FILE = "tables.json"  # @tables-file', f'TABLES_FILE = "{module_name}_tables.json"'
    )
    slave = substitute(
        slave,
        "class GearMeshSlave(VariablesMixin, FmuStateMixin, SteppingMixin, Fmi2Slave):",
        f"class {model_name}(VariablesMixin, FmuStateMixin, SteppingMixin, Fmi2Slave):",
    )
    own["slave"] = slave
    names = own["slave_variables"]
    rows = slave_rows(tables)
    names = substitute(names, "from gear_fmu.export.variables import UNITS  # @units-import", f"UNITS = {UNITS!r}")
    names = substitute(
        names,
        "from gear_fmu.export.variables import DEPENDENCIES  # @dependencies-import",
        f"DEPENDENCIES = {DEPENDENCIES!r}",
    )
    names = substitute(
        names,
        "from gear_fmu.export.variables import slave_rows  # @rows-import",
        f"def slave_rows(tables):\n    return {rows!r}",
    )
    own["slave_variables"] = names
    out = {f"{module_name}_{stem}.py": text for stem, text in own.items()}
    for name, text in out.items():
        found = _PACKAGE_IMPORT.search(text)
        if found:
            line = text[found.start() : text.index("\n", found.start())].strip()
            raise RuntimeError(f"exporter template: {name} still imports the package ({line!r})")
    out[f"{module_name}_kernel.py"] = files.joinpath("kernel.py").read_text(encoding="utf-8")
    out[f"{EXIT_GUARD}.py"] = files.joinpath("exit_guard.py").read_text(encoding="utf-8")
    return out


def build_python_fmu(
    tables: dict, model_name: str, module_name: str, output: Path, compiled_kernel=None, platforms=None
) -> tuple[dict[str, str], str]:
    """Build the PythonFMU FMU of ``tables`` (with its ``model_name`` and ``guid``) into ``output``;
    returns the compiled kernel libraries ({platform: path in the resources}) and the launcher's
    note. ``compiled_kernel`` and ``platforms`` as ``build_fmu`` takes them."""
    builder = installed_builder()
    if builder is None:
        raise RuntimeError("PythonFMU's builder is not the installed one (an FMU's copy was imported first)")
    output.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="gear_fmu_build_") as folder:
        tmp = Path(folder)
        kernel_module = f"{module_name}_kernel"
        # the two C builds at once (each a compiler process): the kernel libraries and the launcher
        with ThreadPoolExecutor(max_workers=2) as pool:
            launcher_build = pool.submit(compile_launcher, tables["guid"], model_name)
            libraries = compile_kernel_libraries(tables, tmp / "kernels", kernel_module, compiled_kernel, platforms)
            compiled_launcher = launcher_build.result()
        sources = runtime_sources(tables, module_name, model_name)
        for name, text in sources.items():
            (tmp / name).write_text(text, encoding="utf-8")
        implementation = tmp / f"{module_name}_slave.py"
        script = tmp / f"{module_name}.py"
        script.write_text(entry_module(model_name, implementation.stem), encoding="utf-8")
        tables_files = write_tables(tables, tmp / f"{module_name}_tables.json", f"{module_name}_hunting.npy")
        extra = sorted((tmp / "kernels").iterdir()) if libraries else []  # one folder per platform, under resources/
        if libraries:  # the slave's map of them (gear_fmu/runtime/slave.py's LIBRARIES_FILE)
            listed = tmp / "kernels" / "kernel_libraries.json"
            listed.write_text(json.dumps(libraries, sort_keys=True), encoding="utf-8")
            extra = [*extra, listed]
        built = builder.build_FMU(
            script,
            dest=tmp / "out",
            project_files=[*(tmp / name for name in sources), *tables_files, *extra],
            canGetAndSetFMUstate=True,
            canSerializeFMUstate=True,
        )
        for name in (module_name, *(Path(name).stem for name in sources)):
            sys.modules.pop(name, None)
        with zipfile.ZipFile(built) as z:
            if f"binaries/linux64/{model_name}.so" not in z.namelist():
                raise RuntimeError(f"the FMU built as {model_name} lacks binaries/linux64/{model_name}.so")
        launcher = add_launcher(Path(built), compiled_launcher)
        shutil.copyfile(built, output)
    return libraries, launcher.note


def installed_builder():
    """PythonFMU's builder, if the imported ``pythonfmu`` is the installed one with its binaries.

    Once an FMU made by PythonFMU has been loaded into this process, ``import pythonfmu`` can resolve
    to the copy inside that FMU's resources, which has no binaries: building with it would give an
    FMU without its shared library. Returns None in that case.
    """
    import pythonfmu
    from pythonfmu.builder import FmuBuilder

    binaries = Path(pythonfmu.__file__).parent / "resources" / "binaries"
    return FmuBuilder if any(binaries.rglob("*.so")) or any(binaries.rglob("*.dll")) else None


def compile_kernel_libraries(
    tables: dict, folder: Path, name: str, wanted: bool | None, platforms=None
) -> dict[str, str]:
    """The C kernel libraries for the Python runtime (see ``build_fmu``), compiled into
    ``folder/<platform>/<name><ext>``; returns platform -> that path relative to ``folder`` (empty
    when not wanted, or when no compiler is found for a build that did not ask for one)."""
    from gear_fmu.export.kernel_library import in_process_kernel_library
    from gear_fmu.export.native_export import (
        CompilerNotFoundError,
        NativeBuildError,
        compile_kernel_library,
        find_compiler,
    )
    from gear_fmu.export.platforms import TARGETS, host_platform, parse_platforms

    if wanted is False:
        if platforms is not None:
            raise ValueError(
                "--platforms chooses the platforms of the compiled kernel library: "
                "it cannot go with --no-kernel-library"
            )
        return {}
    if platforms is None and find_compiler() is None:
        if wanted:
            raise CompilerNotFoundError("compiled_kernel=True needs a C compiler (looked for $CC, cc, gcc, clang)")
        return {}
    out = {}
    for platform in parse_platforms(platforms, 2):
        relative = f"{platform}/{name}{TARGETS[platform].extension}"
        # this machine's: the one the in-process paths run on these tables, compiled once for both
        cached = in_process_kernel_library(tables) if platform == host_platform() else None
        try:
            if cached is not None:
                (folder / relative).parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(cached, folder / relative)
            else:
                compile_kernel_library(tables, folder / relative, platform=platform)
        except NativeBuildError as exc:
            if wanted or platforms is not None:
                raise
            warnings.warn(
                f"the kernel library could not be compiled, the FMU uses the numba kernel instead: {exc}",
                RuntimeWarning,
                stacklevel=4,
            )
            return {}
        out[platform] = relative
    return out


def entry_module(model_name: str, implementation: str) -> str:
    """The module PythonFMU's library loads (``slavemodule.txt``): it imports the slave class from
    ``implementation`` and nothing else.

    PythonFMU 0.7.0 imports this module and then, at every fmi2Instantiate, compiles and runs its
    whole source again in the module's namespace (to find the Fmi2Slave subclass), and releases the
    module's dict once more than it took it. With the slave's 1,500 lines in this file, each
    instance left a copy of every class and function behind: 175 kB per instantiate/free cycle,
    measured. Here a second run only binds the class already imported, and appends the namespace to
    a list, which holds the reference the library releases (8 bytes per instantiation).
    """
    return (
        f'"""PythonFMU entry module of {model_name} (written by gear-fmu build; see gear_fmu.export.python_export.entry_module)."""\n'
        'globals().setdefault("_HELD_BY_PYTHONFMU", []).append(globals())\n'
        f"from {implementation} import {model_name}  # noqa: E402\n"
    )


def substitute(template: str, old: str, new: str) -> str:
    """Replace ``old`` by ``new`` in a runtime template, which must hold ``old`` exactly once.

    A template edit that drops or duplicates a marker would otherwise build an FMU that imports the
    wrong kernel or tables; this stops the build instead.
    """
    count = template.count(old)
    if count != 1:
        raise RuntimeError(f"exporter template: expected exactly one {old!r} in a runtime template, found {count}")
    return template.replace(old, new)


def write_tables(tables: dict, json_path: Path, knots_name: str) -> list[Path]:
    """Write FMU tables as the Python runtime reads them: the JSON part to ``json_path`` and a hunting
    FMU's knots beside it as ``knots_name`` (.npy, little-endian float64, the JSON naming it);
    returns the files written."""
    plain, knots = json_tables(tables)
    written = [json_path]
    if knots is not None:
        path = json_path.parent / knots_name
        np.save(path, np.ascontiguousarray(knots, dtype="<f8"), allow_pickle=False)
        plain = dict(plain, hunting=dict(plain["hunting"], file=knots_name))
        written.append(path)
    json_path.write_text(json.dumps(plain, sort_keys=True, indent=1), encoding="utf-8")
    return written
