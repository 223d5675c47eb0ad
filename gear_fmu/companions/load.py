"""Companion FMU: a load inertia with viscous and constant resisting torque, J w' = T - c w - T_c.

Integrated exactly over each communication step for the held input torque T:
w(t) = s + (w0 - s) exp(-t / tau), s = (T - T_c) / c, tau = J / c. The energy terms are exact
integrals of that solution: ``input_work`` int T w dt (what the driving shaft delivered),
``work`` int (c w^2 + T_c w) dt (what the load consumed) and ``kinetic_energy`` J w^2 / 2; so
input_work = work + kinetic_energy change, by construction (this FMU's own balance is an identity;
the drivetrain audit checks the energy across the FMUs). The resisting torque steps from T_c to
``load_step_torque`` at ``load_step_time`` (a communication point). gear_fmu/native/load.c is this
file in C, operation for operation (squares as products, so both give the same bits).
"""

import math

from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Real
from pythonfmu.enums import Fmi2Status
from pythonfmu_exit_guard import hold_library_until_exit  # copied into the FMU next to this file


class Load(Fmi2Slave):
    description = "Load inertia with viscous and constant load torque; speed [rad/s] from driving torque [N.m]"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.inertia = 0.05
        self.viscous = 0.5
        self.load_torque = 100.0
        self.load_step_time = 1e9
        self.load_step_torque = 100.0
        self.initial_speed = 0.0
        self.torque = 0.0
        self.speed = 0.0
        self.work = 0.0
        self.input_work = 0.0
        P, F = Fmi2Causality.parameter, Fmi2Variability.fixed
        O, C = Fmi2Causality.output, Fmi2Variability.continuous
        self.register_variable(Real("inertia", causality=P, variability=F, description="J [kg.m2]"))
        self.register_variable(
            Real("viscous", causality=P, variability=F, description="Viscous coefficient c [N.m.s/rad]")
        )
        self.register_variable(
            Real("load_torque", causality=P, variability=F, description="Constant resisting torque T_c [N.m]")
        )
        self.register_variable(
            Real("load_step_time", causality=P, variability=F, description="Time of the load step [s]")
        )
        self.register_variable(
            Real("load_step_torque", causality=P, variability=F, description="T_c after the step [N.m]")
        )
        self.register_variable(Real("initial_speed", causality=P, variability=F, description="Speed at t = 0 [rad/s]"))
        self.register_variable(
            Real(
                "torque", causality=Fmi2Causality.input, variability=C, description="Driving torque from the gear [N.m]"
            )
        )
        self.register_variable(
            Real("speed", causality=O, variability=C, initial=Fmi2Initial.exact, description="Load speed [rad/s]")
        )
        self.register_variable(
            Real(
                "work",
                causality=O,
                variability=C,
                initial=Fmi2Initial.exact,
                description="Energy consumed by the load since t = 0, int (c w^2 + T_c w) dt [J]",
            )
        )
        self.register_variable(
            Real(
                "input_work",
                causality=O,
                variability=C,
                initial=Fmi2Initial.exact,
                description="Work of the driving torque since t = 0, int T w dt [J]",
            )
        )
        self.register_variable(
            Real(
                "kinetic_energy",
                causality=O,
                variability=C,
                initial=Fmi2Initial.exact,
                description="J w^2 / 2 [J]",
                getter=lambda: 0.5 * self.inertia * (self.speed * self.speed),
            )
        )

        hold_library_until_exit(self.resources, "Load")  # PythonFMU 0.7 aborts hosts at exit without it

    def exit_initialization_mode(self):
        self.speed = self.initial_speed

    def do_step(self, current_time, step_size):
        if not math.isfinite(self.torque):  # an Error (the launcher's), as native: no retry takes it
            self.log(f"input torque must be finite (got {self.torque}); step refused, state kept", Fmi2Status.error)
            return False
        before = self.speed, self.work, self.input_work
        resisting = self.load_step_torque if current_time >= self.load_step_time - 1e-12 else self.load_torque
        drive = self.torque - resisting
        w0, h, c, j = self.speed, step_size, self.viscous, self.inertia
        if c > 0.0:
            tau = j / c
            s = drive / c
            e1 = -math.expm1(-h / tau)
            e2 = -math.expm1(-2.0 * h / tau)
            self.speed = s + (w0 - s) * (1.0 - e1)
            mean = s * h + (w0 - s) * tau * e1  # int w dt
            square = s * s * h + 2.0 * s * (w0 - s) * tau * e1 + (w0 - s) * (w0 - s) * 0.5 * tau * e2  # int w^2 dt
        else:
            a = drive / j
            self.speed = w0 + a * h
            mean = w0 * h + 0.5 * a * h * h
            square = w0 * w0 * h + w0 * a * h * h + a * a * (h * h * h) / 3.0
        self.work += c * square + resisting * mean
        self.input_work += self.torque * mean
        if not all(math.isfinite(v) for v in (self.speed, self.work, self.input_work)):
            self.speed, self.work, self.input_work = before  # only a finite end is kept
            self.log(
                f"the step at t = {current_time:g} s ended with a non-finite value; step refused, state kept",
                Fmi2Status.discard,
            )
            return False
        return True
