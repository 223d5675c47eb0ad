"""Running gear meshes a sweep can drive: the FMU under fmpy, or its slave class in this process.

Both expose the same small interface (``Stepper``): set the gear speed, take a communication step,
sample the DTE, its rate and the contact state.
"""

from __future__ import annotations

import json
import shutil
import tempfile
from pathlib import Path
from typing import Protocol

from pythonfmu.enums import Fmi2Status

from gear_fmu.export.variables import variables
from gear_fmu.fmu_info import tables_from_fmu
from gear_fmu.systems.host import FMUInitializationError, coerce_start_values

__all__ = ["Stepper", "FmuStepper", "DirectStepper"]


class Stepper(Protocol):
    """What the sweep needs from a running gear mesh."""

    teeth_gear: int

    def set_speed(self, omega: float) -> None: ...

    def step(self, step_size: float) -> None: ...

    def sample(self) -> tuple[float, float, int]: ...

    def close(self) -> None: ...


class FmuStepper:
    """A gear-mesh FMU under fmpy (the validation path)."""

    def __init__(self, path, parameters: dict | None = None, instance_name: str = "sweep"):
        from gear_fmu.systems.host import MeshFMU

        self.fmu = MeshFMU(path, instance_name, parameters=parameters or {})
        tables = tables_from_fmu(path)
        self.teeth_gear = int(tables["teeth_gear"])
        self._raw = self.fmu.raw
        self._set_reals, self._get_reals, self._get_integers = (
            self.fmu.set_reals,
            self.fmu.get_reals_vr,
            self.fmu.get_integers_vr,
        )
        self._vr_speed = [self.fmu.vr("gear_speed")]
        self._vr_real = [self.fmu.vr("dte"), self.fmu.vr("dte_rate")]
        self._vr_contact = [self.fmu.vr("contact_state")]

    def set_speed(self, omega: float) -> None:
        self._set_reals(self._vr_speed, [omega])

    def step(self, step_size: float) -> None:
        self._raw.doStep(currentCommunicationPoint=self.fmu.time, communicationStepSize=step_size)
        self.fmu.time += step_size

    def sample(self) -> tuple[float, float, int]:
        q, v = self._get_reals(self._vr_real)
        return q, v, self._get_integers(self._vr_contact)[0]

    def close(self) -> None:
        self.fmu.close()


class DirectStepper:
    """The FMU's slave class in this process, fed the same tables (the fast path)."""

    def __init__(self, tables: dict, parameters: dict | None = None):
        from gear_fmu.runtime.slave import GearMeshSlave

        declared = {v.name: (v.type, v.causality) for v in variables(tables)}
        values = coerce_start_values(declared, dict(parameters or {}))  # the same check as the fmpy path
        from gear_fmu.export.python_export import write_tables
        from gear_fmu.export.table_format import json_tables

        if "hunting" in tables and json_tables(tables)[1] is None:
            raise ValueError(
                "these hunting-period tables have no knots (a native FMU compiles them into its binary): "
                "run it with via='fmu'"
            )
        self._dir = tempfile.TemporaryDirectory(prefix="gear_fmu_direct_")
        write_tables(tables, Path(self._dir.name) / "tables.json", "hunting.npy")
        _offer_compiled_kernel(tables, Path(self._dir.name))
        slave = GearMeshSlave(instance_name="direct", resources=self._dir.name)
        slave.setup_experiment(0.0)
        slave.enter_initialization_mode()
        for key, value in values.items():
            setattr(slave, key, value)
        slave.exit_initialization_mode()
        refused = [m.msg for m in slave.log_queue if m.status >= Fmi2Status.error]
        if refused:
            self._dir.cleanup()
            raise FMUInitializationError("initialization refused: " + "; ".join(refused))
        self.slave = slave
        self.teeth_gear = int(tables["teeth_gear"])
        self.time = 0.0

    def set_speed(self, omega: float) -> None:
        self.slave.gear_speed = omega

    def step(self, step_size: float) -> None:
        if not self.slave.do_step(self.time, step_size):
            message = "; ".join(m.msg for m in self.slave.log_queue[-3:])
            raise RuntimeError(f"doStep refused at t = {self.time:g} s: {message}")
        self.time += step_size

    def sample(self) -> tuple[float, float, int]:
        return self.slave.mesh_state()

    def run_point(self, period: float, transient_cycles: int, samples_per_cycle: int, q_out, contact_out) -> None:
        """``transient_cycles`` steps of ``period`` [s], then len(q_out) steps of period / samples_per_cycle,
        sampling q [m] and the contact state after each, in one kernel call (``GearMeshSlave.run_point``)."""
        self.time = self.slave.run_point(self.time, period, transient_cycles, samples_per_cycle, q_out, contact_out)

    def close(self) -> None:
        self._dir.cleanup()


def _offer_compiled_kernel(tables: dict, folder: Path) -> None:
    """Put the C kernel library of ``tables`` (``gear_fmu.export.kernel_library``) beside them in
    ``folder``, the resources of an in-process slave, as a Python FMU carries its own: the slave
    then runs it instead of compiling kernel.py with numba. Nothing is put there without one."""
    from importlib import resources

    from gear_fmu.export.kernel_library import in_process_kernel_library
    from gear_fmu.runtime.kernel_loader import platform_tuple
    from gear_fmu.runtime.slave import KERNEL_FILE, LIBRARIES_FILE

    library = in_process_kernel_library(tables)
    if library is None:
        return
    platform = platform_tuple()
    (folder / platform).mkdir()
    shutil.copyfile(library, folder / platform / library.name)
    (folder / KERNEL_FILE).write_bytes(resources.files("gear_fmu.runtime").joinpath("kernel.py").read_bytes())
    (folder / LIBRARIES_FILE).write_text(json.dumps({platform: f"{platform}/{library.name}"}), encoding="utf-8")
