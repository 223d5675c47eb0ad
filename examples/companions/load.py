"""Companion FMU: a load inertia with viscous and constant resisting torque, J w' = T - c w - T_c.

Integrated exactly over each communication step for the held input torque.
"""

import math

from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Real


class Load(Fmi2Slave):
    description = "Load inertia with viscous and constant load torque; speed [rad/s] from driving torque [N.m]"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.inertia = 0.05
        self.viscous = 0.5
        self.load_torque = 100.0
        self.initial_speed = 0.0
        self.torque = 0.0
        self.speed = 0.0
        P, F = Fmi2Causality.parameter, Fmi2Variability.fixed
        self.register_variable(Real("inertia", causality=P, variability=F, description="J [kg.m2]"))
        self.register_variable(Real("viscous", causality=P, variability=F, description="Viscous coefficient c [N.m.s/rad]"))
        self.register_variable(Real("load_torque", causality=P, variability=F, description="Constant resisting torque T_c [N.m]"))
        self.register_variable(Real("initial_speed", causality=P, variability=F, description="Speed at t = 0 [rad/s]"))
        self.register_variable(Real("torque", causality=Fmi2Causality.input, variability=Fmi2Variability.continuous,
                                    description="Driving torque from the gear [N.m]"))
        self.register_variable(Real("speed", causality=Fmi2Causality.output, variability=Fmi2Variability.continuous,
                                    initial=Fmi2Initial.exact, description="Load speed [rad/s]"))

    def exit_initialization_mode(self):
        self.speed = self.initial_speed

    def do_step(self, current_time, step_size):
        drive = self.torque - self.load_torque
        if self.viscous > 0.0:
            steady = drive / self.viscous
            self.speed = steady + (self.speed - steady) * math.exp(-self.viscous * step_size / self.inertia)
        else:
            self.speed += drive / self.inertia * step_size
        return math.isfinite(self.speed)
