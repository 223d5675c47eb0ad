"""Companion FMU: an intermediate shaft with a gear on it, J w' = T - T_s, T_s = k phi + c (w - w_out).

The gear end (inertia J: the stage-1 gear body) takes the stage-1 mesh torque T and returns its
speed w; the other end turns at ``output_speed`` (the stage-2 pinion, held by its mesh FMU) and
receives the shaft torque T_s. The twist phi' = w - w_out. Integrated with RK4 on 16 sub-steps of
each communication step for the held inputs (the system is linear: RK4 is accurate to (h w)^4).
gear_fmu/native/shaft.c is this file in C, operation for operation.
"""

import math

from companion_outputs import FiniteOutputs  # copied into the FMU next to this file
from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Real
from pythonfmu.enums import Fmi2Status
from pythonfmu_exit_guard import hold_library_until_exit  # copied into the FMU next to this file

SUBSTEPS = 16


class Shaft(FiniteOutputs, Fmi2Slave):
    description = (
        "Torsional shaft with a gear inertia at its input end; speed and shaft torque from torque and output speed"
    )

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.inertia = 0.0077
        self.stiffness = 2.0e4
        self.damping = 1.0
        self.initial_twist = 0.0
        self.initial_speed = 0.0
        self.torque = 0.0
        self.output_speed = 0.0
        self.speed = 0.0
        self.twist = 0.0
        P, F = Fmi2Causality.parameter, Fmi2Variability.fixed
        I, O, C = Fmi2Causality.input, Fmi2Causality.output, Fmi2Variability.continuous
        self.register_variable(Real("inertia", causality=P, variability=F, description="J of the gear end [kg.m2]"))
        self.register_variable(
            Real("stiffness", causality=P, variability=F, description="Torsional stiffness k [N.m/rad]")
        )
        self.register_variable(
            Real("damping", causality=P, variability=F, description="Torsional damping c [N.m.s/rad]")
        )
        self.register_variable(Real("initial_twist", causality=P, variability=F, description="phi at t = 0 [rad]"))
        self.register_variable(Real("initial_speed", causality=P, variability=F, description="w at t = 0 [rad/s]"))
        self.register_variable(Real("torque", causality=I, variability=C, description="Torque on the gear end [N.m]"))
        self.register_variable(
            Real("output_speed", causality=I, variability=C, description="Speed of the output end [rad/s]")
        )
        self.register_variable(
            Real(
                "speed",
                causality=O,
                variability=C,
                initial=Fmi2Initial.exact,
                description="Speed of the gear end [rad/s]",
            )
        )
        self.register_variable(
            Real(
                "shaft_torque",
                causality=O,
                variability=C,
                initial=Fmi2Initial.exact,
                description="Torque the shaft passes to the output end, k phi + c phi' [N.m]",
                getter=lambda: self.stiffness * self.twist + self.damping * (self.speed - self.output_speed),
            )
        )

        hold_library_until_exit(self.resources, "Shaft")  # PythonFMU 0.7 aborts hosts at exit without it

    def exit_initialization_mode(self):
        self.speed = self.initial_speed
        self.twist = self.initial_twist

    def _rates(self, w, phi):
        shaft = self.stiffness * phi + self.damping * (w - self.output_speed)
        return (self.torque - shaft) / self.inertia, w - self.output_speed

    def do_step(self, current_time, step_size):
        for name in ("torque", "output_speed"):  # an Error (the launcher's), as native: no retry takes it
            if not math.isfinite(getattr(self, name)):
                self.log(
                    f"input {name} must be finite (got {getattr(self, name)}); step refused, state kept",
                    Fmi2Status.error,
                )
                return False
        h = step_size / SUBSTEPS
        w, phi = self.speed, self.twist
        for _ in range(SUBSTEPS):
            a1, b1 = self._rates(w, phi)
            a2, b2 = self._rates(w + 0.5 * h * a1, phi + 0.5 * h * b1)
            a3, b3 = self._rates(w + 0.5 * h * a2, phi + 0.5 * h * b2)
            a4, b4 = self._rates(w + h * a3, phi + h * b3)
            w += h / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4)
            phi += h / 6.0 * (b1 + 2 * b2 + 2 * b3 + b4)
        if not (math.isfinite(w) and math.isfinite(phi)):
            self.log(
                f"the step at t = {current_time:g} s ended with a non-finite value; step refused, state kept",
                Fmi2Status.discard,
            )
            return False
        self.speed, self.twist = w, phi  # only a finite end is kept
        return True
