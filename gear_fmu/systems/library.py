"""The two machines the examples and ``gear-fmu ssp`` build: a drivetrain and a two-stage reducer.

Their companion FMUs (motor, load, shaft) are PythonFMU slaves whose sources ship in
``gear_fmu/companions``, or with ``runtime="native"`` their C twins (``gear_fmu/native/motor.c``
etc., :mod:`gear_fmu.export.companion_export`), so that a native system holds no PythonFMU at all; both are
built once into the cache folder, keyed by their source. The mesh FMUs come from the FMU cache
(:func:`gear_fmu.export.cache.cached_fmu`).

* ``drivetrain``: motor -> mesh (built-in pair reducer-25-50, 2:1) -> load. Motor
  T_m = T_stall (1 - w_p / w_0), T_stall = 200 N.m, w_0 = 400 rad/s, with a rotor of 0.001 kg.m2
  that the mesh carries (``extra_pinion_inertia``); load J = 0.05 kg.m2, c = 0.5 N.m.s,
  T_c = 100 N.m stepping to 150 N.m at 0.15 s.
* ``two-stage``: motor -> stage 1 (reducer-25-50) -> shaft (gear 1 body, k_s = 2e4 N.m/rad) ->
  stage 2 (hcr-40-60, 1.5:1) -> load (no load step).

Both run every mesh in the pinion mass model: each mesh FMU holds its pinion, the next FMU its gear.
"""

from __future__ import annotations

import hashlib
from importlib import resources
from pathlib import Path

from gear_fmu.export.variables import MASS_MODELS
from gear_fmu.systems.system import Component, Connection, System

__all__ = [
    "MOTOR",
    "ROTOR_INERTIA",
    "LOAD",
    "SHAFT",
    "DEFAULT_EXPERIMENTS",
    "companion_fmu",
    "drivetrain_fmus",
    "drivetrain_system",
    "two_stage_fmus",
    "two_stage_system",
    "system_by_name",
    "SYSTEM_NAMES",
    "COUPLED",
    "coupled_drivetrain",
]

MOTOR = {"stall_torque": 200.0, "no_load_speed": 400.0}
ROTOR_INERTIA = 0.001  # kg.m2, the motor rotor, carried by the first pinion
LOAD = {
    "inertia": 0.05,
    "viscous": 0.5,
    "load_torque": 100.0,
    "initial_speed": 0.0,
    "load_step_time": 0.15,
    "load_step_torque": 150.0,
}
SHAFT = {"stiffness": 2.0e4, "damping": 1.0}
# (stop time, communication step) [s]: the drivetrain's coupling needs about 1e-5 s at its 2.7 kHz
# mesh mode, the two-stage reducer's 5e-6 s at its 5.2 kHz stage-2 mode (1e-5 s diverges).
DEFAULT_EXPERIMENTS = {"drivetrain": (0.35, 1e-5), "two-stage": (0.15, 5e-6)}
SYSTEM_NAMES = tuple(DEFAULT_EXPERIMENTS)


def companion_fmu(name: str, folder: Path | None = None, runtime: str = "python") -> Path:
    """The FMU of a companion (``motor``, ``load`` or ``shaft``), built once per source version:
    a PythonFMU slave (``runtime="python"``) or plain C (``"native"``, gear_fmu.export.companion_export)."""
    from gear_fmu.export.paths import cache_dir

    if runtime == "native":
        from gear_fmu.export.companion_export import build_native_companion, source_digest

        folder = Path(folder) if folder is not None else cache_dir() / "companions"
        target = folder / f"{name}-native-{source_digest(name)[:12]}.fmu"
        if not target.is_file():
            folder.mkdir(parents=True, exist_ok=True)
            partial = target.with_name(target.name + ".part")
            build_native_companion(name, partial)
            partial.replace(target)
        return target
    if runtime != "python":
        raise ValueError(f"runtime must be python or native (got {runtime!r})")
    from gear_fmu.export.companion_export import build_python_companion, python_support_digest

    text = resources.files("gear_fmu").joinpath("companions", f"{name}.py").read_bytes()
    folder = Path(folder) if folder is not None else cache_dir() / "companions"
    folder.mkdir(parents=True, exist_ok=True)
    digest = hashlib.sha256(text + python_support_digest().encode()).hexdigest()
    target = folder / f"{name}-{digest[:12]}.fmu"
    if not target.is_file():
        partial = target.with_name(target.name + ".part")
        build_python_companion(name, text, partial)
        partial.replace(target)
    return target


def _mesh(pair_name: str, torque_range, runtime: str) -> Path:
    from gear_fmu.export.cache import cached_fmu
    from model import load_pair

    return cached_fmu(load_pair(pair_name), torque_range=torque_range, runtime=runtime)


def _own_mesh(pair, covering: float, runtime: str) -> Path:
    """The mesh FMU of a user's pair (a GearPair, a built-in name or a pair file), its table the
    pair's default one widened to ``covering`` [N m], the largest torque the system puts on it."""
    from gear_fmu.export.build import default_table
    from gear_fmu.export.cache import cached_fmu
    from model import GearPair, load_pair

    pair = pair if isinstance(pair, GearPair) else load_pair(pair)
    table = default_table(pair, covering=covering)
    return cached_fmu(pair, torque_range=table.torque_range, torques=table.torques, runtime=runtime)


# The torque a mesh of the systems must carry beyond the motor's stall torque (start-up overshoot).
_COVER = 1.25


def drivetrain_fmus(runtime: str = "python", folder: Path | None = None, pair=None) -> dict[str, Path]:
    """motor, load and mesh FMUs of the drivetrain (the mesh table reaches above the stall torque).
    ``pair`` (a GearPair, a built-in name or a pair file) replaces the reducer-25-50 mesh."""
    mesh = (
        _mesh("reducer-25-50", (10.0, 250.0), runtime)
        if pair is None
        else _own_mesh(pair, _COVER * MOTOR["stall_torque"], runtime)
    )
    return {
        "mesh": mesh,
        "motor": companion_fmu("motor", folder, runtime),
        "load": companion_fmu("load", folder, runtime),
    }


def drivetrain_system(paths: dict[str, Path], mass_model: str = "pinion", mesh=None, motor=None, load=None) -> System:
    """The motor - mesh - load system (start values may be overridden per component)."""
    motor_start, load_start = {**MOTOR, **(motor or {})}, {**LOAD, **(load or {})}
    # The mesh's inputs start at what the motor and the load give at t = 0 (the pinion mass model
    # takes its initial pinion speed from the initial gear speed; a master that starts every input
    # at its start value then begins in a consistent state).
    mesh_start = {
        "mass_model": MASS_MODELS[mass_model],
        "extra_pinion_inertia": ROTOR_INERTIA,
        "gear_speed": load_start["initial_speed"],
        "pinion_torque": motor_start["stall_torque"],
        **(mesh or {}),
    }
    return System(
        name="drivetrain",
        components=(
            Component("motor", paths["motor"], motor_start),
            Component("load", paths["load"], load_start),
            Component("mesh", paths["mesh"], mesh_start),
        ),
        connections=(
            Connection("motor", "torque", "mesh", "pinion_torque"),
            Connection("mesh", "pinion_speed", "motor", "speed"),
            Connection("mesh", "gear_torque", "load", "torque"),
            Connection("load", "speed", "mesh", "gear_speed"),
        ),
    )


def two_stage_fmus(runtime: str = "python", folder: Path | None = None, pair=None, pair2=None) -> dict[str, Path]:
    """motor, shaft, load and both mesh FMUs of the two-stage reducer; ``pair`` and ``pair2`` (a
    GearPair, a built-in name or a pair file) replace stage 1 (reducer-25-50) and stage 2 (hcr-40-60).
    Stage 2's table covers the stall torque times stage 1's ratio."""
    from model import GearPair, load_pair

    first = None if pair is None else (pair if isinstance(pair, GearPair) else load_pair(pair))
    ratio = 2.0 if first is None else first.gear.teeth / first.pinion.teeth
    return {
        "mesh1": _mesh("reducer-25-50", (10.0, 250.0), runtime)
        if first is None
        else _own_mesh(first, _COVER * MOTOR["stall_torque"], runtime),
        "mesh2": _mesh("hcr-40-60", (10.0, 450.0), runtime)
        if pair2 is None
        else _own_mesh(pair2, _COVER * MOTOR["stall_torque"] * ratio, runtime),
        "motor": companion_fmu("motor", folder, runtime),
        "shaft": companion_fmu("shaft", folder, runtime),
        "load": companion_fmu("load", folder, runtime),
    }


def two_stage_system(paths: dict[str, Path], mesh1=None, mesh2=None, shaft=None, load=None, motor=None) -> System:
    """motor -> stage 1 -> shaft -> stage 2 -> load; the shaft holds the stage-1 gear body."""
    from gear_fmu.fmu_info import tables_from_fmu

    gear1 = tables_from_fmu(paths["mesh1"])["gear_inertia"]
    return System(
        name="two_stage_gearbox",
        components=(
            Component("motor", paths["motor"], {**MOTOR, **(motor or {})}),
            Component("shaft", paths["shaft"], {"inertia": gear1, **SHAFT, **(shaft or {})}),
            Component(
                "load",
                paths["load"],
                {**LOAD, "load_step_time": 1e9, "load_step_torque": LOAD["load_torque"], **(load or {})},
            ),
            Component(
                "mesh1",
                paths["mesh1"],
                {
                    "mass_model": 1,
                    "extra_pinion_inertia": ROTOR_INERTIA,
                    "gear_speed": 0.0,
                    "pinion_torque": MOTOR["stall_torque"],
                    **(mesh1 or {}),
                },
            ),
            Component(
                "mesh2", paths["mesh2"], {"mass_model": 1, "gear_speed": 0.0, "pinion_torque": 0.0, **(mesh2 or {})}
            ),
        ),
        connections=(
            Connection("motor", "torque", "mesh1", "pinion_torque"),
            Connection("mesh1", "pinion_speed", "motor", "speed"),
            Connection("mesh1", "gear_torque", "shaft", "torque"),
            Connection("shaft", "speed", "mesh1", "gear_speed"),
            Connection("shaft", "shaft_torque", "mesh2", "pinion_torque"),
            Connection("mesh2", "pinion_speed", "shaft", "output_speed"),
            Connection("mesh2", "gear_torque", "load", "torque"),
            Connection("load", "speed", "mesh2", "gear_speed"),
        ),
    )


# The coupled drivetrain: a constant drive torque on the pinion shaft, the gear shaft's load of the
# drivetrain before its step; at steady speed r T_drive = c w_g + T_c, w_g = 100 rad/s through 2:1.
# The step is the iterated coupling's (run_fmpy(iterate=True)); with the speeds held it takes 1e-6 s.
COUPLED = {"drive_torque": 100.0, "load_torque": 150.0, "stop_time": 0.05, "step": 1e-5}


def coupled_drivetrain(runtime: str = "python", pair="reducer-25-50", drive_torque: float = COUPLED["drive_torque"]):
    """The mesh in the coupling layout between two shaft models: (System, tables).

    Both shafts are load companions (J w' = T - c w - T_c): the pinion shaft with the pinion body
    and the motor rotor (``ROTOR_INERTIA``), no viscous loss and T_c = -``drive_torque`` (a constant
    drive), the gear shaft with the drivetrain's load (J = 0.05 kg.m2 with the gear body, c = 0.5
    N.m.s, T_c = 150 N.m). The mesh FMU (``build_fmu(..., ports="coupling")``) takes both speeds,
    returns both torques and reads its table at the drive torque. ``tables`` are the mesh FMU's
    (``fmu_tables``), for a reference model of the same pair.
    """
    from gear_fmu.export.build import default_table, fmu_tables
    from gear_fmu.export.cache import cached_fmu
    from model import GearPair, load_pair

    pair = pair if isinstance(pair, GearPair) else load_pair(pair)
    table = default_table(pair, covering=_COVER * abs(drive_torque))
    tables = fmu_tables(pair, table.torque_range, table.torques)
    mesh = cached_fmu(pair, table.torque_range, table.torques, runtime=runtime, ports="coupling")
    load = companion_fmu("load", runtime=runtime)
    pinion_start = {
        "inertia": tables["pinion_inertia"] + ROTOR_INERTIA,
        "viscous": 0.0,
        "load_torque": -drive_torque,
        "load_step_time": 1e9,
        "load_step_torque": -drive_torque,
        "initial_speed": 0.0,
    }
    load_start = {**LOAD, "load_torque": COUPLED["load_torque"], "load_step_time": 1e9}
    load_start["load_step_torque"] = load_start["load_torque"]
    system = System(
        name="coupled_drivetrain",
        components=(
            Component("pinion", load, pinion_start),
            Component("load", load, load_start),
            Component("mesh", mesh, {"load_torque": drive_torque, "pinion_speed": 0.0, "gear_speed": 0.0}),
        ),
        connections=(
            Connection("pinion", "speed", "mesh", "pinion_speed"),
            Connection("load", "speed", "mesh", "gear_speed"),
            Connection("mesh", "pinion_torque", "pinion", "torque"),
            Connection("mesh", "gear_torque", "load", "torque"),
        ),
    )
    return system, tables


def system_by_name(name: str, runtime: str = "python", pair=None, pair2=None) -> System:
    """``drivetrain`` or ``two-stage``, with its FMUs built; ``pair`` replaces the drivetrain's mesh
    or the reducer's first stage, ``pair2`` its second stage (a GearPair, a built-in name or a file)."""
    if name == "drivetrain":
        if pair2 is not None:
            raise ValueError("the drivetrain has one mesh: give its pair with --pair (--pair2 is the two-stage's)")
        return drivetrain_system(drivetrain_fmus(runtime, pair=pair))
    if name == "two-stage":
        return two_stage_system(two_stage_fmus(runtime, pair=pair, pair2=pair2))
    raise ValueError(f"unknown system {name!r}; choose one of {', '.join(SYSTEM_NAMES)}")
