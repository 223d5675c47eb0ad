"""Benchmark of the gear-mesh FMU under fmpy against a solve_ivp(RK45) slave and an empty slave.

    python benchmarks/bench_fmu.py [--duration 1.0] [--baseline-duration 1.0]

Pair B-1.37 at 170 N.m with fm near fn, communication step 1e-4 s, driven through fmpy's FMU2Slave
loop as a co-simulation master would: set both inputs, doStep, get all eight outputs, every step.
All three FMUs are built and timed in this run (ours and the empty one best of 3); the ratios are printed.
"""

from __future__ import annotations

import argparse
import json
import math
import tempfile
import time
from pathlib import Path

from pythonfmu.builder import FmuBuilder

from gear_fmu.build import build_fmu, fmu_tables
from gear_fmu.host import OUTPUTS, MeshFMU
from model import load_pair, mesh_stiffness

HERE = Path(__file__).parent


def loop(fmu: MeshFMU, steps: int, step: float, torque: float, speed: float) -> float:
    raw = fmu.raw
    vr_in = [fmu.vr("pinion_torque"), fmu.vr("gear_speed")]
    kinds = {v.name: v.type for v in fmu.description.modelVariables}
    vr_real = [fmu.vr(n) for n in OUTPUTS if kinds[n] == "Real"]
    vr_int = [fmu.vr(n) for n in OUTPUTS if kinds[n] == "Integer"]
    t = fmu.time
    started = time.perf_counter()
    for _ in range(steps):
        raw.setReal(vr_in, [torque, speed])
        raw.doStep(currentCommunicationPoint=t, communicationStepSize=step)
        raw.getReal(vr_real)
        if vr_int:
            raw.getInteger(vr_int)
        t += step
    return time.perf_counter() - started


def build_plain(script: Path, folder: Path, tables: dict) -> Path:
    work = folder / script.stem
    work.mkdir()
    (work / "tables.json").write_text(json.dumps(tables))
    src = work / script.name
    src.write_text(script.read_text())
    return FmuBuilder.build_FMU(src, dest=folder, project_files=[work / "tables.json"])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=1.0, help="simulated time of our FMU [s]")
    ap.add_argument("--baseline-duration", type=float, default=1.0, help="simulated time of the RK45 baseline [s]")
    args = ap.parse_args(argv)
    pair = load_pair("B-1.37")
    torque, step = 170.0, 1e-4
    fn = mesh_stiffness(pair, torque).natural_frequency
    speed = 2 * math.pi * fn / pair.gear.teeth
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        ours_path = build_fmu(pair, tmp / "ours.fmu").path
        tables = fmu_tables(pair)
        base_path = build_plain(HERE / "slaves" / "baseline_rk45.py", tmp, tables)
        empty_path = build_plain(HERE / "slaves" / "empty.py", tmp, tables)
        params = {"gear_speed": speed, "pinion_torque": torque}
        with MeshFMU(ours_path, "ours", parameters=params) as fmu:
            started = time.perf_counter()
            loop(fmu, 1, step, torque, speed)  # first step: numba compiles the kernel
            compile_s = time.perf_counter() - started
            steps = int(round(args.duration / step))
            t_ours = min(loop(fmu, steps, step, torque, speed) for _ in range(3))  # best of 3 (1 s each)
        with MeshFMU(empty_path, "empty", parameters=params) as fmu:
            t_empty = min(loop(fmu, steps, step, torque, speed) for _ in range(3))
        with MeshFMU(base_path, "baseline", parameters=params) as fmu:
            base_steps = int(round(args.baseline_duration / step))
            t_base = loop(fmu, base_steps, step, torque, speed) * steps / base_steps
    per = lambda t: t / steps * 1e6
    print(f"B-1.37 at {torque} N.m, fm = fn = {fn:.0f} Hz, {steps} steps of {step:g} s ({args.duration:g} s simulated)")
    print(f"  our FMU              {t_ours:8.3f} s   {per(t_ours):7.1f} us/step   (numba compile on first step: {compile_s:.2f} s, not included)")
    print(f"  empty PythonFMU      {t_empty:8.3f} s   {per(t_empty):7.1f} us/step")
    print(f"  solve_ivp(RK45) FMU  {t_base:8.3f} s   {per(t_base):7.1f} us/step"
          + ("" if base_steps == steps else f"   (measured over {base_steps} steps, scaled)"))
    print(f"ratio baseline / ours: {t_base / t_ours:6.1f}x   (target >= 30x)")
    print(f"ours / empty per step: {t_ours / t_empty:6.2f}x   (target <= 2x); our cost above the empty FMU: {per(t_ours) - per(t_empty):.1f} us/step")


if __name__ == "__main__":
    main()
