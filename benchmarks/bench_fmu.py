"""Benchmark of the gear-mesh FMU, both runtimes, against their floors and a solve_ivp(RK45) slave.

    python benchmarks/bench_fmu.py [--duration 1.0] [--baseline-duration 1.0] [--sweep-steps 600]

Pair B-1.37 at 170 N.m with f_m near f_n, communication step 1e-4 s. Every FMU is built and
timed in this run; each ratio is of two numbers measured here:

1. **Per step under fmpy** (set both inputs, doStep, get the outputs, as a master would), best of 3:
   the native FMU against an *empty native FMU built the same way* (our fmi2Functions.c, config.h
   and flags around a model whose step does nothing: ``slaves/empty_native.c``), which is the
   limit of fmpy's ctypes calls; the Python FMU against the empty PythonFMU slave (its limit);
   and the RK45 slave against ours.
2. **doStep alone in a C host** (``tests/c_host/fmi2_host.c``): the native FMU against the Python
   one, which its launcher starts there with nothing preloaded.
3. **Start-up**: a fresh process instantiates, initialises and takes the first step, in the C
   host and under fmpy (fmpy's unzip of the FMU reported apart): the Python FMU with its kernel
   compiled into it as a C library (the default where a compiler is found), and with the numba
   kernel, its on-disk cache cold (emptied before each run) and warm.
4. **The 600-step sweep** (500 -> 3500 Hz, 40 + 10 cycles, 16 samples per cycle, one direction)
   through fmpy with each runtime, and the same fmpy calls on the empty PythonFMU slave (the
   floor of any PythonFMU sweep).
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

from pythonfmu.builder import FmuBuilder

from gear_fmu.analysis.sweep import SweepSettings, run_sweep
from gear_fmu.export.build import _tables_digest, build_fmu, fmu_tables
from gear_fmu.export.native_export import WRAPPERS, _zip, find_compiler, model_description, source_files
from gear_fmu.export.platforms import compile_shared_library, host_platform
from gear_fmu.systems.host import OUTPUTS, MeshFMU
from model import load_pair, mesh_stiffness

HERE = Path(__file__).parent
ROOT = HERE.parent


def loop(fmu: MeshFMU, steps: int, step: float, torque: float, speed: float) -> float:
    """Seconds for ``steps`` set + doStep + get cycles, with Python's garbage collector paused (as timeit
    does), so a collection the previous FMU's loop made due does not land in this one's time."""
    raw = fmu.raw
    vr_in = [fmu.vr("pinion_torque"), fmu.vr("gear_speed")]
    kinds = {v.name: v.type for v in fmu.description.modelVariables}
    vr_real = [fmu.vr(n) for n in OUTPUTS if kinds[n] == "Real"]
    vr_int = [fmu.vr(n) for n in OUTPUTS if kinds[n] == "Integer"]
    set_real, get_real, get_int = fmu.set_reals, fmu.get_reals_vr, fmu.get_integers_vr
    t = fmu.time
    gc.collect()
    gc.disable()
    try:
        started = time.perf_counter()
        for _ in range(steps):
            set_real(vr_in, [torque, speed])
            raw.doStep(currentCommunicationPoint=t, communicationStepSize=step)
            get_real(vr_real)
            if vr_int:
                get_int(vr_int)
            t += step
        elapsed = time.perf_counter() - started
    finally:
        gc.enable()
    fmu.time = t
    return elapsed


def build_plain(script: Path, folder: Path, tables: dict) -> Path:
    """A PythonFMU slave from benchmarks/slaves with the pair's tables as a resource."""
    work = folder / script.stem
    work.mkdir()
    (work / "tables.json").write_text(json.dumps(tables))
    src = work / script.name
    src.write_text(script.read_text())
    return FmuBuilder.build_FMU(src, dest=folder, project_files=[work / "tables.json"])


def build_empty_native(tables: dict, folder: Path, compiler: str) -> Path:
    """The native FMU with slaves/empty_native.c in place of the model's files (gearmesh.c and the units
    it shares the model with), built by the same exporter steps and compiler flags."""
    import fmpy

    name, token = "GearMesh_Empty", "00000000-0000-5000-8000-000000000000"
    sources = source_files(tables, name, token, 2)
    sources["empty_native.c"] = (HERE / "slaves" / "empty_native.c").read_bytes()  # its own logging and states
    binary = folder / "empty.so"
    compile_shared_library(sources, ("empty_native.c", WRAPPERS[2]), host_platform(), binary, binary.name, compiler)
    members = {"modelDescription.xml": model_description(tables, name, token, 2),
               f"binaries/{fmpy.platform}/{name}.so": binary.read_bytes()}
    path = folder / "empty_native.fmu"
    _zip(members, path)
    return path


def interleaved(paths: dict[str, Path], params, steps, step, torque, speed, rounds=5) -> dict[str, float]:
    """Best time of each FMU over ``rounds`` rounds, every round running each FMU's loop once.

    Interleaving keeps slow phases of this shared machine (frequency ramps, a busy neighbour) from
    favouring whichever FMU ran first: every ratio compares loops run side by side.
    """
    fmus = {key: MeshFMU(path, key, parameters=params) for key, path in paths.items()}
    try:
        for fmu in fmus.values():
            loop(fmu, 100, step, torque, speed)  # warm-up (and numba's compile for the Python FMU)
        best = {key: math.inf for key in fmus}
        for _ in range(rounds):
            for key, fmu in fmus.items():
                best[key] = min(best[key], loop(fmu, steps, step, torque, speed))
        return best
    finally:
        for fmu in fmus.values():
            fmu.close()


STARTUP = """
import sys, time
t0 = time.perf_counter()
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
path = sys.argv[1]
md = read_model_description(path)
folder = extract(path)
t1 = time.perf_counter()
fmu = FMU2Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="s")
fmu.instantiate()
fmu.setupExperiment(startTime=0.0)
fmu.enterInitializationMode()
fmu.exitInitializationMode()
fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-4)
t2 = time.perf_counter()
print(t1 - t0, t2 - t1, flush=True)
"""


def startup_fmpy(path: Path, kernel_cache: Path | None = None, cold: bool = False) -> tuple[float, float]:
    """(import + unzip, instantiate to first step's end) [s] in a fresh Python process, best of 3.

    ``kernel_cache`` sets $GEAR_FMU_KERNEL_CACHE (where the numba kernel keeps its machine code);
    ``cold`` empties it before every run, so each one compiles.
    """
    import os
    import shutil

    env = dict(os.environ)
    if kernel_cache is not None:
        env["GEAR_FMU_KERNEL_CACHE"] = str(kernel_cache)
    runs = []
    for _ in range(3):
        if cold and kernel_cache is not None:
            shutil.rmtree(kernel_cache, ignore_errors=True)
        out = subprocess.run([sys.executable, "-c", STARTUP, str(path)], capture_output=True, text=True, timeout=300,
                             env=env)
        runs.append(tuple(float(x) for x in out.stdout.split()))
    return min(r[0] for r in runs), min(r[1] for r in runs)


def fmpy_sweep(path: Path, settings: SweepSettings, teeth_gear: int, params: dict) -> float:
    """Seconds for the calls ``run_sweep(via="fmu")`` makes (set the speed per point, doStep, get q,
    q' and the contact state per sample), on any FMU with those variables: ours or the empty slave."""
    fmu = MeshFMU(path, "sweep", parameters=params)
    try:
        raw = fmu.raw
        kinds = {v.name: v.type for v in fmu.description.modelVariables}
        vr_speed, vr_real = [fmu.vr("gear_speed")], [fmu.vr("dte"), fmu.vr("dte_rate")]
        vr_contact = [fmu.vr("contact_state")]
        get_contact = fmu.get_integers_vr if kinds["contact_state"] == "Integer" else fmu.get_reals_vr
        t = 0.0
        n = settings.samples_per_cycle * settings.recorded_cycles
        gc.collect()
        gc.disable()
        started = time.perf_counter()
        for f in settings.frequencies("up"):
            fmu.set_reals(vr_speed, [2 * math.pi * f / teeth_gear])
            period = 1.0 / f
            for _ in range(settings.transient_cycles):
                raw.doStep(currentCommunicationPoint=t, communicationStepSize=period)
                t += period
            h = period / settings.samples_per_cycle
            for _ in range(n):
                raw.doStep(currentCommunicationPoint=t, communicationStepSize=h)
                t += h
                fmu.get_reals_vr(vr_real)
                get_contact(vr_contact)
        return time.perf_counter() - started
    finally:
        gc.enable()
        fmu.close()


def c_host(folder: Path, compiler: str) -> Path:
    import fmpy

    exe = folder / "fmi2_host"
    subprocess.run([compiler, "-std=c99", "-O2", f"-I{Path(fmpy.__file__).parent / 'c-code'}", "-o", str(exe),
                    str(ROOT / "tests" / "c_host" / "fmi2_host.c"), "-ldl", "-lm", "-pthread"], check=True)
    return exe


def host_bench(exe: Path, fmu: Path, folder: Path, steps: int, step: float = 1e-4) -> tuple[float, float, float]:
    """(doStep, set+doStep+get, start-up) [s] from the C host, nothing preloaded and no Python on PATH
    (the Python FMU's launcher loads its interpreter)."""
    target = folder / f"{fmu.stem}-host"
    with zipfile.ZipFile(fmu) as z:
        z.extractall(target)
        md = z.read("modelDescription.xml").decode()
    guid = md.split('guid="', 1)[1].split('"', 1)[0]
    ident = md.split('modelIdentifier="', 1)[1].split('"', 1)[0]
    lib = target / "binaries" / "linux64" / f"{ident}.so"
    env = {"PATH": "/usr/bin:/bin"}
    runs = []
    for _ in range(3):
        out = subprocess.run([str(exe), "bench", str(lib), guid, str(steps), repr(step)], capture_output=True, text=True, env=env,
                             timeout=600)
        line = out.stdout.strip().splitlines()
        if not line:
            raise RuntimeError(f"C host failed on {fmu.name}: {out.stderr[-500:]}")
        runs.append(tuple(float(x) for x in line[-1].split()))
    return tuple(min(r[k] for r in runs) for k in range(3))


def operating_point(script: str, duration: float):
    """(compiler, pair, torque [N m], step [s], f_n [Hz], gear speed [rad/s], start values, steps) of
    the benchmarks: B-1.37 at 170 N.m with f_m = f_n, steps of 1e-4 s over ``duration`` [s]; exits
    with a message when there is no C compiler."""
    compiler = find_compiler()
    if compiler is None:
        sys.exit(f"{script}: no C compiler found (cc, gcc or clang): the native runtime cannot be built")
    pair = load_pair("B-1.37")
    torque, step = 170.0, 1e-4
    fn = mesh_stiffness(pair, torque).natural_frequency
    speed = 2 * math.pi * fn / pair.gear.teeth
    params = {"gear_speed": speed, "pinion_torque": torque}
    return compiler, pair, torque, step, fn, speed, params, int(round(duration / step))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=1.0, help="simulated time per timed loop [s]")
    ap.add_argument("--baseline-duration", type=float, default=1.0, help="simulated time of the RK45 baseline [s]")
    ap.add_argument("--sweep-steps", type=int, default=600, help="frequency steps of the sweep comparison")
    args = ap.parse_args(argv)
    compiler, pair, torque, step, fn, speed, params, steps = operating_point("bench_fmu", args.duration)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        python_fmu = build_fmu(pair, tmp / "python.fmu").path
        native2 = build_fmu(pair, tmp / "native2.fmu", runtime="native").path
        native3 = build_fmu(pair, tmp / "native3.fmu", runtime="native", fmi_version=3).path
        tables = fmu_tables(pair)
        empty_native = build_empty_native(dict(tables, guid=_tables_digest(tables)), tmp, compiler)
        empty_python = build_plain(HERE / "slaves" / "empty.py", tmp, tables)
        rk45 = build_plain(HERE / "slaves" / "baseline_rk45.py", tmp, tables)

        t = interleaved({"native2": native2, "native3": native3, "empty_native": empty_native, "python": python_fmu,
                         "empty_python": empty_python}, params, steps, step, torque, speed)
        base_steps = int(round(args.baseline_duration / step))
        with MeshFMU(rk45, "baseline", parameters=params) as fmu:
            t["rk45"] = loop(fmu, base_steps, step, torque, speed) * steps / base_steps
        per = {k: v / steps * 1e6 for k, v in t.items()}

        exe = c_host(tmp, compiler)
        host = {h: (host_bench(exe, native2, tmp, 100_000, h), host_bench(exe, python_fmu, tmp, 20_000, h))
                for h in (1e-4, 1e-5)}
        host_native, host_python = host[1e-4]
        start_native = startup_fmpy(native2)
        start_python = startup_fmpy(python_fmu)
        numba_fmu = build_fmu(pair, tmp / "python_numba.fmu", compiled_kernel=False).path
        start_numba_cold = startup_fmpy(numba_fmu, tmp / "kernel-cache", cold=True)
        start_numba_warm = startup_fmpy(numba_fmu, tmp / "kernel-cache")

        settings = SweepSettings(steps=args.sweep_steps, direction="up")
        sweeps = {}
        for key, path in (("python", python_fmu), ("native2", native2), ("native3", native3)):
            sweeps[key] = run_sweep(path, torque, settings).elapsed_seconds
        loops = {key: math.inf for key in ("python", "empty_python")}
        for _ in range(3):  # interleaved, best of 3
            for key, path in (("python", python_fmu), ("empty_python", empty_python)):
                loops[key] = min(loops[key], fmpy_sweep(path, settings, pair.gear.teeth, {"pinion_torque": torque}))
        # The kernel's own work in that sweep: the direct path runs the same kernel steps, one call per point.
        from gear_fmu.fmu_info import tables_from_fmu

        direct_tables = tables_from_fmu(python_fmu)
        run_sweep(direct_tables, torque, SweepSettings(steps=2, direction="up"), via="direct")
        kernel_work = min(run_sweep(direct_tables, torque, settings, via="direct").elapsed_seconds for _ in range(3))

    print(f"B-1.37 at {torque:g} N.m, f_m = f_n = {fn:.0f} Hz, communication step {step:g} s")
    print(f"\n1. per step under fmpy (set + doStep + get), {steps} steps, best of 5 interleaved rounds")
    for key, label in (("native2", "native FMU, FMI 2.0"), ("native3", "native FMU, FMI 3.0"),
                       ("empty_native", "empty native FMU (the limit)"), ("python", "Python FMU"),
                       ("empty_python", "empty PythonFMU slave"), ("rk45", "solve_ivp(RK45) PythonFMU slave")):
        print(f"   {label:34s} {per[key]:8.2f} us/step")
    print(f"   native / empty native:  {t['native2'] / t['empty_native']:6.2f}x   (target <= 1.5x)")
    print(f"   Python / native:        {t['python'] / t['native2']:6.2f}x faster native")
    print(f"   Python / empty Python:  {t['python'] / t['empty_python']:6.2f}x   (target <= 2x)")
    print(f"   RK45 slave / Python:    {t['rk45'] / t['python']:6.1f}x   (target >= 30x)")
    print("\n2. C host (dlopen, plain fmi2 calls), best of 3; the native doStep is the compiled RK4 loop itself")
    for h, (nat, pyt) in host.items():
        substeps = math.ceil(h / min(1 / (64 * fn), 2 * math.pi / (64 * pair.gear.teeth * speed)) - 1e-9)
        print(f"   step {h:g} s ({substeps:2d} RK4 sub-steps): doStep native {nat[0] * 1e6:6.2f} us, Python {pyt[0] * 1e6:6.2f} us"
              f" -> native {pyt[0] / nat[0]:5.1f}x faster (target >= 20x); set+doStep+get native {nat[1] * 1e6:6.2f} us,"
              f" Python {pyt[1] * 1e6:6.2f} us")
    print(f"   start-up to the end of the first step: native {host_native[2] * 1e3:7.2f} ms   "
          f"Python {host_python[2] * 1e3:7.1f} ms (its launcher loads libpython)")
    print("\n3. start-up in a fresh Python process under fmpy, best of 3 (fmpy import + unzip | instantiate .. first step)")
    print(f"   native FMU   {start_native[0] * 1e3:7.1f} ms | {start_native[1] * 1e3:7.2f} ms   (target <= 10 ms)")
    print(f"   Python FMU   {start_python[0] * 1e3:7.1f} ms | {start_python[1] * 1e3:7.1f} ms   "
          f"(its kernel compiled into the FMU as a C library; target <= 200 ms) -> native {start_python[1] / start_native[1]:.0f}x faster")
    print(f"   Python FMU, numba kernel (compiled_kernel=False): cold cache {start_numba_cold[1] * 1e3:7.1f} ms, "
          f"warm cache {start_numba_warm[1] * 1e3:7.1f} ms   (before the cache: about 1830 ms in every process)")
    print(f"\n4. {args.sweep_steps}-step sweep 500-3500 Hz through fmpy (40 + 10 cycles, 16 samples per cycle)")
    for key, label in (("python", "Python FMU"), ("native2", "native FMU, FMI 2.0"), ("native3", "native FMU, FMI 3.0")):
        print(f"   {label:22s} {sweeps[key]:6.2f} s   ({sweeps['python'] / sweeps[key]:4.2f}x the Python FMU's speed)")
    print(f"   the sweep's fmpy calls alone, best of 3 interleaved: Python FMU {loops['python']:.2f} s, "
          f"empty PythonFMU slave {loops['empty_python']:.2f} s -> {loops['python'] / loops['empty_python']:.2f}x the empty slave "
          f"(target <= 1.3x)")
    floor = loops["empty_python"] + kernel_work
    print(f"   its floor, the empty slave's calls + the kernel's own work (the direct sweep, {kernel_work:.2f} s): "
          f"{floor:.2f} s = {floor / loops['empty_python']:.2f}x the empty slave; ours is {loops['python'] / floor:.2f}x that floor")


if __name__ == "__main__":
    main()
