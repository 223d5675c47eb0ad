"""What every PythonFMU companion does on a read: an output that is not finite is an Error.

A companion computes an output from its inputs when it is read (the motor's torque from its speed,
the shaft's torque from its output speed, the coupling's torques from both speeds), so a NaN or an
infinite input would come back as a NaN output with status OK. ``FiniteOutputs.get_real`` logs an
Error naming the output instead; gear-fmu's launcher returns fmi2Error for a call that logged one,
as the native companions' instance (``gear_fmu/native/companion.c``) returns GM_ERROR. The build
copies this file into each companion FMU next to its module, as ``companion_outputs``.
"""

import math

from pythonfmu.enums import Fmi2Status


class FiniteOutputs:
    """A mixin before ``Fmi2Slave``: its ``get_real`` with the check (``self.vars`` and ``self.log``
    are the slave's)."""

    def get_real(self, vrs):
        values = super().get_real(vrs)
        for vr, value in zip(vrs, values):
            if not math.isfinite(value):
                self.log(
                    f"{self.vars[vr].name} is not finite (got {value}): an input it reads is not finite; "
                    "set finite inputs",
                    Fmi2Status.error,
                )
        return values
