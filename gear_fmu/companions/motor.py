"""Companion FMU: a motor with a linear speed-torque curve, T = T_stall (1 - w / w_0).

gear_fmu/native/motor.c is this file in C.
"""

from companion_outputs import FiniteOutputs  # copied into the FMU next to this file
from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Real
from pythonfmu_exit_guard import hold_library_until_exit  # copied into the FMU next to this file


class Motor(FiniteOutputs, Fmi2Slave):
    description = "Motor with a linear torque-speed curve; torque [N.m] from shaft speed [rad/s]"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.stall_torque = 200.0
        self.no_load_speed = 400.0
        self.speed = 0.0
        self.register_variable(
            Real(
                "stall_torque",
                causality=Fmi2Causality.parameter,
                variability=Fmi2Variability.fixed,
                description="Torque at zero speed [N.m]",
            )
        )
        self.register_variable(
            Real(
                "no_load_speed",
                causality=Fmi2Causality.parameter,
                variability=Fmi2Variability.fixed,
                description="Speed at zero torque [rad/s]",
            )
        )
        self.register_variable(
            Real(
                "speed",
                causality=Fmi2Causality.input,
                variability=Fmi2Variability.continuous,
                description="Shaft speed [rad/s]",
            )
        )
        self.register_variable(
            Real(
                "torque",
                causality=Fmi2Causality.output,
                variability=Fmi2Variability.continuous,
                initial=Fmi2Initial.exact,
                description="Shaft torque [N.m]",
                getter=lambda: self.stall_torque * (1.0 - self.speed / self.no_load_speed),
            )
        )

        hold_library_until_exit(self.resources, "Motor")  # PythonFMU 0.7 aborts hosts at exit without it

    def do_step(self, current_time, step_size):
        return True
