"""Empty slave for benchmarks/bench_fmu.py: the gear-mesh interface with a do_step that does nothing.

Its per-step cost under fmpy is the floor that any PythonFMU slave has.
"""

from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Integer, Real


class EmptyMesh(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.pinion_torque, self.gear_speed = 170.0, 100.0
        I, O, C = Fmi2Causality.input, Fmi2Causality.output, Fmi2Variability.continuous
        self.register_variable(Real("pinion_torque", causality=I, variability=C))
        self.register_variable(Real("gear_speed", causality=I, variability=C))
        for name in ("pinion_speed", "gear_torque", "dte", "dte_rate", "mesh_force", "mesh_stiffness", "mesh_frequency"):
            setattr(self, name, 0.0)
            self.register_variable(Real(name, causality=O, variability=C, initial=Fmi2Initial.exact))
        # An Integer, as in the gear-mesh FMU: fmpy reads Integers and Reals through different calls.
        self.contact_state = 0
        self.register_variable(Integer("contact_state", causality=O, variability=Fmi2Variability.discrete,
                                       initial=Fmi2Initial.exact))

    def do_step(self, t, h):
        return True
