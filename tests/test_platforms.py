"""Native FMUs for every platform: what the binaries are, and the same numbers wherever they run.

* The binaries' formats, architectures, dependencies and exports, read from their headers
  (tests/binary_formats.py), for all five platforms; macOS cannot run here, so its checks are these.
* The Windows DLL under wine and the aarch64 library under qemu-user, driven by the strict C master
  compiled for that platform (tests/hosts.py), against x86_64 Linux over 20 000 steps with tooth
  separation: the same bits. The kernel's only transcendental functions are its own portable sine
  and cosine (kernel.py's cos_sin), so no platform's libm can move them.
* A serialized state saved on one platform and restored on another continues bit for bit.

A machine without a cross compiler or emulator skips those tests with the package to install.
"""

from __future__ import annotations

import math
import shutil
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest

from gear_fmu.export.build import build_fmu
from gear_fmu.cli import main
from gear_fmu.export.native_export import SOURCES, compile_binaries
from gear_fmu.export.platforms import PLATFORMS, ToolchainMissingError, parse_platforms, require_toolchains
from model import load_pair

from binary_formats import fat_slices, kind, macho
from hosts import host_for, value_references

pytestmark = pytest.mark.slow  # pytest -m 'not slow' leaves it out (README)

MODEL = "GearMesh_B_1_37"
OUTPUTS = ["dte", "dte_rate", "mesh_force", "mesh_stiffness", "mesh_potential_energy", "input_work"]


def _missing(platforms) -> str | None:
    try:
        require_toolchains(platforms)
    except ToolchainMissingError as exc:
        return str(exc)
    return None


def _members(path: Path) -> dict[str, bytes]:
    with zipfile.ZipFile(path) as z:
        return {n: z.read(n) for n in z.namelist()}


@pytest.fixture(scope="module")
def all_platforms(tmp_path_factory):
    """B-1.37 built with --platforms all for FMI 3.0 (by the CLI) and FMI 2.0: {version: members}."""
    why = _missing(PLATFORMS)
    if why:
        pytest.skip(why)
    folder = tmp_path_factory.mktemp("platforms")
    assert main(["build", "B-1.37", "--runtime", "native", "--fmi", "3", "--platforms", "all",
                 "-o", str(folder / "b3.fmu")]) == 0
    spec = build_fmu(load_pair("B-1.37"), folder / "b2.fmu", runtime="native", fmi_version=2, platforms="all")
    return {3: _members(folder / "b3.fmu"), 2: _members(spec.path), "guid": spec.tables["guid"], "folder": folder,
            "tables": spec.tables}


def test_platform_lists():
    assert parse_platforms("all", 3) == PLATFORMS
    assert parse_platforms("all", 2) == ("x86_64-linux", "x86_64-windows", "x86_64-darwin", "aarch64-darwin")
    assert parse_platforms(" x86_64-windows,x86_64-linux ", 2) == ("x86_64-linux", "x86_64-windows")
    assert len(parse_platforms(None, 3)) == 1  # the build machine's alone
    with pytest.raises(ValueError, match="FMI 2.0 has no binary folder name for aarch64-linux"):
        parse_platforms("x86_64-linux,aarch64-linux", 2)
    with pytest.raises(ValueError, match="unknown platform 'win64'; choose from x86_64-linux"):
        parse_platforms("win64", 3)
    with pytest.raises(ValueError, match="at least one"):
        parse_platforms(",", 3)


def test_a_missing_toolchain_is_one_line_naming_the_package(capsys, monkeypatch):
    monkeypatch.setenv("PATH", "/nonexistent")
    assert main(["build", "B-1.37", "--runtime", "native", "--fmi", "3", "--platforms", "aarch64-linux"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["gear-fmu: error: no compiler for aarch64-linux: apt-get install gcc-aarch64-linux-gnu "
                   "libc6-dev-arm64-cross"]


def test_fmi3_all_has_the_five_binaries_of_the_right_kind(all_platforms):
    binaries = {n: d for n, d in all_platforms[3].items() if n.startswith("binaries/")}
    assert sorted(binaries) == sorted([
        f"binaries/x86_64-linux/{MODEL}.so", f"binaries/aarch64-linux/{MODEL}.so",
        f"binaries/x86_64-windows/{MODEL}.dll", f"binaries/x86_64-darwin/{MODEL}.dylib",
        f"binaries/aarch64-darwin/{MODEL}.dylib"])
    from gear_fmu.fmu_info import describe_fmu

    assert describe_fmu(all_platforms["folder"] / "b3.fmu")["binaries"] == sorted(PLATFORMS)  # gear-fmu info
    kinds = {n.split("/")[1]: kind(d) for n, d in binaries.items()}
    assert kinds == {"x86_64-linux": ("elf", "x86_64"), "aarch64-linux": ("elf", "aarch64"),
                     "x86_64-windows": ("pe", "x86_64"), "x86_64-darwin": ("macho", "x86_64"),
                     "aarch64-darwin": ("macho", "arm64")}
    if shutil.which("file"):
        folder = all_platforms["folder"] / "b3"
        with zipfile.ZipFile(all_platforms["folder"] / "b3.fmu") as z:
            z.extractall(folder)
        said = subprocess.run(["file", *sorted(str(folder / n) for n in binaries)], capture_output=True, text=True).stdout
        assert "ARM aarch64" in said and "PE32+ executable (DLL)" in said and "Mach-O 64-bit arm64" in said


def test_fmi2_all_has_linux64_win64_and_a_universal_darwin64(all_platforms):
    binaries = {n: d for n, d in all_platforms[2].items() if n.startswith("binaries/")}
    assert sorted(binaries) == sorted([f"binaries/linux64/{MODEL}.so", f"binaries/win64/{MODEL}.dll",
                                       f"binaries/darwin64/{MODEL}.dylib"])
    fat = binaries[f"binaries/darwin64/{MODEL}.dylib"]
    assert kind(fat) == ("fat", "x86_64,arm64")
    for cpu, offset, size, align in fat_slices(fat):
        assert offset % (1 << align) == 0
        assert macho(fat[offset:offset + size]).cpu == {0x01000007: "x86_64", 0x0100000C: "arm64"}[cpu]
    exports = [macho(fat[o:o + s]).exports for _, o, s, _ in fat_slices(fat)]
    assert all({"fmi2Instantiate", "fmi2DoStep", "fmi2SerializeFMUstate"} <= e and "fmi3DoStep" not in e for e in exports)
    if shutil.which("llvm-lipo-14"):
        path = all_platforms["folder"] / "darwin64.dylib"
        path.write_bytes(fat)
        info = subprocess.run(["llvm-lipo-14", "-info", str(path)], capture_output=True, text=True).stdout
        assert "x86_64 arm64" in info


@pytest.mark.parametrize("platform, minimum", [("x86_64-darwin", "10.13"), ("aarch64-darwin", "11.0")])
def test_macos_binaries_load_on_their_minimum_os_with_libsystem_alone(all_platforms, platform, minimum):
    info = macho(all_platforms[3][f"binaries/{platform}/{MODEL}.dylib"])
    assert info.filetype == 6  # MH_DYLIB
    assert info.minimum_os == minimum
    assert info.dylibs == ["/usr/lib/libSystem.B.dylib"]
    assert info.install_name == f"@rpath/{MODEL}.dylib"
    assert {"fmi3InstantiateCoSimulation", "fmi3DoStep", "fmi3SerializeFMUState", "fmi3GetFloat64"} <= info.exports
    assert not any(name.startswith("gm_") for name in info.exports)  # the model stays hidden
    if platform == "aarch64-darwin":
        assert info.signed  # arm64 macOS refuses unsigned code; the linker signs it ad hoc
    fat = all_platforms[2][f"binaries/darwin64/{MODEL}.dylib"]
    slices = {(i := macho(fat[o:o + s])).cpu: i for _, o, s, _ in fat_slices(fat)}
    thin = slices["x86_64" if platform == "x86_64-darwin" else "arm64"]
    assert thin.minimum_os == minimum and thin.dylibs == info.dylibs and "fmi2DoStep" in thin.exports


def test_windows_dll_imports_only_kernel32_and_msvcrt(all_platforms, tmp_path):
    objdump = shutil.which("x86_64-w64-mingw32-objdump")
    if objdump is None:
        pytest.skip("needs binutils-mingw-w64-x86-64 (apt)")
    for version, name in ((2, f"binaries/win64/{MODEL}.dll"), (3, f"binaries/x86_64-windows/{MODEL}.dll")):
        path = tmp_path / f"fmi{version}.dll"
        path.write_bytes(all_platforms[version][name])
        text = subprocess.run([objdump, "-p", str(path)], capture_output=True, text=True).stdout
        imports = sorted(line.split(":")[1].strip() for line in text.splitlines() if "DLL Name:" in line)
        assert imports == ["KERNEL32.dll", "msvcrt.dll"]
        assert f"fmi{version}DoStep" in text and f"fmi{version}Instantiate" in text


def test_aarch64_library_needs_glibc_2_17_at_most(all_platforms, tmp_path):
    readelf = shutil.which("readelf")
    if readelf is None:
        pytest.skip("needs binutils (readelf)")
    path = tmp_path / "aarch64.so"
    path.write_bytes(all_platforms[3][f"binaries/aarch64-linux/{MODEL}.so"])
    text = subprocess.run([readelf, "-W", "--dyn-syms", "--version-info", str(path)], capture_output=True,
                          text=True).stdout
    versions = {tuple(int(x) for x in v.split("_")[1].split(".")) for v in
                {w.strip("()").split("@")[-1] for w in text.split() if "GLIBC_" in w} if v.startswith("GLIBC_")}
    assert versions and max(versions) <= (2, 17)
    assert " fmi3DoStep" in text


# ---------------------------------------------------------------- the same numbers on every platform

def separating_inputs(steps: int = 20_000) -> np.ndarray:
    """B-1.37 at 20 N.m near its resonance (f_m = 2700 Hz), where the teeth separate, h = 1e-5 s."""
    rows = np.empty((steps, 3))
    rows[:, 0] = 1e-5
    rows[:, 1] = 20.0
    rows[:, 2] = 2 * math.pi * 2700.0 / 50
    return rows


@pytest.fixture(scope="module")
def libraries(all_platforms):
    """The FMI 2.0 library of each platform that runs here: linux64 and win64 from the FMU, and an
    aarch64 one compiled from the FMU's own sources/ (FMI 2.0 names no folder for it)."""
    return _fmi2_libraries(all_platforms[2], all_platforms["folder"] / "fmi2")


def _fmi2_libraries(members: dict[str, bytes], folder: Path) -> dict[str, Path]:
    """An FMI 2.0 FMU's linux64 and win64 libraries written to ``folder``, and an aarch64 one
    compiled from its sources/: {platform: path}."""
    out = {}
    for platform, name in (("x86_64-linux", f"binaries/linux64/{MODEL}.so"),
                           ("x86_64-windows", f"binaries/win64/{MODEL}.dll")):
        out[platform] = folder / name
        out[platform].parent.mkdir(parents=True, exist_ok=True)
        out[platform].write_bytes(members[name])
    sources = {n.split("/", 1)[1]: d for n, d in members.items() if n.startswith("sources/")}
    (name, data), = compile_binaries(sources, SOURCES[2], ["aarch64-linux"], 3, MODEL).items()
    out["aarch64-linux"] = folder / "binaries" / name
    out["aarch64-linux"].parent.mkdir(parents=True, exist_ok=True)
    out["aarch64-linux"].write_bytes(data)
    return out


@pytest.fixture(scope="module")
def hosts(tmp_path_factory):
    folder = tmp_path_factory.mktemp("hosts")
    return {p: host_for(p, folder) for p in ("x86_64-linux", "x86_64-windows", "aarch64-linux")}


def _host(hosts, platform):
    host, why = hosts[platform]
    if host is None:
        pytest.skip(why)
    return host


@pytest.fixture(scope="module")
def linux_run(all_platforms, libraries, hosts, tmp_path_factory):
    host = _host(hosts, "x86_64-linux")
    folder = tmp_path_factory.mktemp("linux")
    vrs = value_references(all_platforms["tables"], OUTPUTS)
    run = host.run(libraries["x86_64-linux"], all_platforms["guid"], separating_inputs(), vrs, "10000",
                   folder / "state.bin", folder=folder)
    assert run.ok, run.stdout
    return run, folder / "state.bin"


def test_the_reference_run_separates(linux_run):
    run, _ = linux_run
    potential = run.outputs[:, OUTPUTS.index("mesh_potential_energy")]
    apart = np.count_nonzero(potential == 0.0)
    assert 100 < apart < potential.size - 100  # the teeth separate and come back into mesh


@pytest.mark.parametrize("platform", ["x86_64-windows", "aarch64-linux"])
def test_other_platforms_reproduce_x86_64_linux_bit_for_bit(all_platforms, libraries, hosts, linux_run, platform,
                                                            tmp_path):
    host = _host(hosts, platform)
    reference, state = linux_run
    vrs = value_references(all_platforms["tables"], OUTPUTS)
    run = host.run(libraries[platform], all_platforms["guid"], separating_inputs(), vrs, "10000",
                   tmp_path / "state.bin", folder=tmp_path)
    assert run.ok, run.stdout
    assert np.array_equal(run.outputs.view(np.uint64), reference.outputs.view(np.uint64))
    assert (tmp_path / "state.bin").read_bytes() == state.read_bytes()  # the serialized state too


@pytest.mark.parametrize("saved_on, restored_on", [("x86_64-linux", "x86_64-windows"),
                                                   ("x86_64-linux", "aarch64-linux"),
                                                   ("x86_64-windows", "x86_64-linux"),
                                                   ("aarch64-linux", "x86_64-windows")])
def test_a_state_moves_across_platforms(all_platforms, libraries, hosts, linux_run, saved_on, restored_on, tmp_path):
    saver, restorer = _host(hosts, saved_on), _host(hosts, restored_on)
    reference, _ = linux_run
    vrs = value_references(all_platforms["tables"], OUTPUTS)
    rows, guid = separating_inputs(), all_platforms["guid"]
    saved = saver.run(libraries[saved_on], guid, rows, vrs, "10000", tmp_path / "state.bin", folder=tmp_path)
    assert saved.ok, saved.stdout
    resumed = restorer.run(libraries[restored_on], guid, rows, vrs, "resume", tmp_path / "state.bin", "10000",
                           folder=tmp_path)
    assert resumed.ok, resumed.stdout
    assert resumed.outputs.shape == (10_000, len(OUTPUTS))
    assert np.array_equal(resumed.outputs, reference.outputs[10_000:])


def test_the_python_runtime_kernel_library_for_several_platforms(tmp_path):
    wanted = ("x86_64-linux", "x86_64-windows", "aarch64-darwin")
    why = _missing(wanted)
    if why:
        pytest.skip(why)
    spec = build_fmu(load_pair("B-1.37"), tmp_path / "py.fmu", platforms=",".join(wanted))
    assert spec.platforms == wanted and spec.kernel_library
    members = _members(spec.path)
    kernels = {n.split("/")[1]: d for n, d in members.items() if n.startswith("resources/") and "_kernel." in n
               and not n.endswith(".py")}
    assert {p: kind(d) for p, d in kernels.items()} == {
        "x86_64-linux": ("elf", "x86_64"), "x86_64-windows": ("pe", "x86_64"), "aarch64-darwin": ("macho", "arm64")}
    assert {"gk_bound_advance", "gk_layout", "gk_cos_sin"} <= macho(kernels["aarch64-darwin"]).exports
    from gear_fmu.systems.host import MeshFMU

    with MeshFMU(spec.path, parameters={"gear_speed": 100.0}) as fmu:  # and runs here on its Linux library
        fmu.step(1e-3)
        assert math.isfinite(fmu.get("dte"))


@pytest.fixture(scope="module")
def hunting_libraries(tmp_path_factory):
    """A hunting-period FMU (B-1.37 with a root crack and a pitch error: the knot tables, 3 torques)
    for FMI 2.0: its linux64 and win64 binaries, an aarch64 one from its sources, and its GUID."""
    why = _missing(["x86_64-windows", "aarch64-linux"])
    if why:
        pytest.skip(why)
    folder = tmp_path_factory.mktemp("hunting-platforms")
    pair = load_pair("B-1.37", {"pinion.crack_tooth": 25, "pinion.crack_depth": 2e-3,
                                "pinion.flank_deviations": [0.0] * 10 + [5e-6] + [0.0] * 39})
    spec = build_fmu(pair, folder / "h.fmu", (10.0, 200.0), 3, runtime="native", fmi_version=2,
                     platforms="x86_64-linux,x86_64-windows")
    return _fmi2_libraries(_members(spec.path), folder), spec.tables


def test_a_hunting_fmu_gives_the_same_bits_on_every_platform(hunting_libraries, hosts, tmp_path):
    """The knot path (Hermite interpolants, the phase over 50 cycles) under wine and qemu-user."""
    libraries, tables = hunting_libraries
    vrs = value_references(tables, OUTPUTS)
    rows = separating_inputs(6000)
    runs = {}
    for platform in ("x86_64-linux", "x86_64-windows", "aarch64-linux"):
        host = _host(hosts, platform)
        runs[platform] = host.run(libraries[platform], tables["guid"], rows, vrs, "3000", tmp_path / f"{platform}.bin",
                                  folder=tmp_path)
        assert runs[platform].ok, runs[platform].stdout
    reference = runs["x86_64-linux"].outputs.view(np.uint64)
    for platform in ("x86_64-windows", "aarch64-linux"):
        assert np.array_equal(runs[platform].outputs.view(np.uint64), reference), platform
        assert (tmp_path / f"{platform}.bin").read_bytes() == (tmp_path / "x86_64-linux.bin").read_bytes()
