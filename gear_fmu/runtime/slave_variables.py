"""The PythonFMU slave's variables: registered from the one variable table, set and read with checks.

The variables are ``gear_fmu.export.variables.variables(tables)``, the table the native runtime's
model descriptions and value references come from, so both runtimes declare the same names, value
references, causalities, units and ranges (``tests/test_native.py``). Setting refuses, with an error
log and nothing changed, what PythonFMU would raise for (an unknown reference, a wrong type, an
output, a fixed parameter after initialisation); reading returns finite values only, and an output
read after a new input is brought up to date first (co-simulation's direct feedthrough). The model
description adds the units, the ranges, the outputs' dependencies on the inputs and their initial
"calculated".

A template as slave.py is: ``gear_fmu.export.build`` copies it into each FMU under its own name,
with the table, units and dependencies written in as literals.
"""

from __future__ import annotations

import math

from pythonfmu import Boolean, Fmi2Causality, Fmi2Initial, Fmi2Variability, Integer, Real
from pythonfmu.enums import Fmi2Status

# The build writes these three in as literals (gear_fmu.export.build), one marked line each.
# isort: off
from gear_fmu.export.variables import DEPENDENCIES  # @dependencies-import
from gear_fmu.export.variables import UNITS  # @units-import
from gear_fmu.export.variables import slave_rows  # @rows-import

# isort: on
from gear_fmu.runtime.fmi_support import (  # @runtime-import
    STEPPING,
    TERMINATED,
    UnitReal,
    never_raises,
    nothing,
    zeros,
)

__all__ = ["VariablesMixin"]


class VariablesMixin:
    """The variables of ``GearMeshSlave`` (gear_fmu.runtime.slave), which provides the instance's
    attributes, ``_data`` (its tables), ``_refresh_calculated`` and ``_feed_through``."""

    # ---------------------------------------------------------------- registration
    def _register_variables(self, getters):
        """Register the FMU's variables in the table's order (value reference = position), each output
        with its getter from ``getters`` {name: callable}; parameters, inputs and constants are this
        instance's attributes of the same names."""
        causalities = {
            "input": Fmi2Causality.input,
            "output": Fmi2Causality.output,
            "parameter": Fmi2Causality.parameter,
            "local": Fmi2Causality.local,
        }
        variabilities = {
            "continuous": Fmi2Variability.continuous,
            "discrete": Fmi2Variability.discrete,
            "fixed": Fmi2Variability.fixed,
            "constant": Fmi2Variability.constant,
        }
        for name, type_name, causality, variability, unit, description, _, _, reference in slave_rows(self._data):
            options = {
                "causality": causalities[causality],
                "variability": variabilities[variability],
                "description": description,
            }
            if causality == "output":
                options.update(initial=Fmi2Initial.exact, getter=getters[name])
            if type_name == "Real":
                var = UnitReal(name, unit=unit, **options)
            else:
                var = {"Integer": Integer, "Boolean": Boolean}[type_name](name, **options)
            if reference == len(self.vars):
                self.register_variable(var)
            else:  # past a gap (the native runtime's FMI 3.0 time and Model Exchange variables): an output
                var.value_reference = reference  # with its getter, which is all register_variable adds
                self.vars[reference] = var
        self._fixed_refs = frozenset(vr for vr, v in self.vars.items() if v.causality == Fmi2Causality.parameter)
        # The inputs a master sets every step: always settable, so setReal skips the checks for them.
        self._real_inputs = frozenset(
            vr for vr, v in self.vars.items() if v.causality == Fmi2Causality.input and isinstance(v, Real)
        )
        # Getters by type, for the per-step reads of the outputs (an unknown reference takes the checked path).
        self._getters = {
            kind: {vr: v.getter for vr, v in self.vars.items() if isinstance(v, kind)}
            for kind in (Real, Integer, Boolean)
        }
        # The outputs whose getters return a float (or int) as they are, for the per-step reads.
        self._real_getters = {
            vr: v.getter for vr, v in self.vars.items() if isinstance(v, Real) and v.causality == Fmi2Causality.output
        }
        self._integer_getters = {
            vr: v.getter
            for vr, v in self.vars.items()
            if isinstance(v, Integer) and v.causality == Fmi2Causality.output
        }

    # ---------------------------------------------------------------- setters and getters
    # PythonFMU raises (and so returns fmi2Fatal) for an unknown value reference, a wrong type or an
    # output; it cannot return fmi2Error. These refuse such a value with an error log instead and
    # return fmi2OK: nothing is changed, and the host process is never put at risk.
    def _accepted(self, vrs, values, kind, type_name):
        """The (vrs, values) that may be set now; every refused one is logged with the reason."""
        keep_vrs, keep_values = [], []
        for vr, value in zip(vrs, values):
            var = self.vars.get(vr)
            if var is None:
                self.log(f"value reference {vr} is not a variable of this FMU; the value is refused", Fmi2Status.error)
            elif not isinstance(var, kind):
                self.log(
                    f"value reference {vr} ({var.name}) is not {type_name} variable; the value is refused",
                    Fmi2Status.error,
                )
            elif var.causality == Fmi2Causality.output:
                self.log(f"{var.name} is an output and cannot be set; the value is refused", Fmi2Status.error)
            elif var.causality == Fmi2Causality.local:
                self.log(f"{var.name} is a constant and cannot be set; the value is refused", Fmi2Status.error)
            elif self._phase == TERMINATED:
                self.log(f"{var.name} cannot be set after terminate; the value is refused", Fmi2Status.error)
            elif self._initialized and vr in self._fixed_refs:
                self.log(f"parameter {var.name} is fixed after initialization; the value is kept", Fmi2Status.error)
            else:
                keep_vrs.append(vr)
                keep_values.append(value)
        return keep_vrs, keep_values

    @never_raises(nothing)
    def set_real(self, vrs, values):
        if self._real_inputs.issuperset(vrs) and self._phase != TERMINATED:  # the per-step case: inputs only
            super().set_real(vrs, values)
        else:
            super().set_real(*self._accepted(vrs, values, Real, "a Real"))

    @never_raises(nothing)
    def set_integer(self, vrs, values):
        super().set_integer(*self._accepted(vrs, values, Integer, "an Integer"))

    @never_raises(nothing)
    def set_boolean(self, vrs, values):
        super().set_boolean(*self._accepted(vrs, values, Boolean, "a Boolean"))

    @never_raises(nothing)
    def set_string(self, vrs, values):
        if vrs:
            self.log("this FMU has no String variables; the values are refused", Fmi2Status.error)

    def _values(self, vrs, kind, type_name, convert):
        if not self._initialized:
            self._refresh_calculated()
        getters = self._getters[kind]
        try:  # the per-step case: every reference is of this type
            return [convert(getters[vr]()) for vr in vrs]
        except KeyError:
            pass
        out = []
        for vr in vrs:
            var = self.vars.get(vr)
            if isinstance(var, kind):
                out.append(convert(var.getter()))
            else:
                what = "not a variable of this FMU" if var is None else f"{var.name}, not {type_name} variable"
                self.log(f"value reference {vr} is {what}; 0 is returned", Fmi2Status.error)
                out.append(convert(0))
        return out

    def get_real(self, vrs):
        # The per-step case, without the wrapper's call: outputs after initialization, whose getters
        # return floats as they are. Anything else (or raised) takes the checked path.
        inputs = self._output_inputs
        if (self.pinion_torque != inputs[0] or self.gear_speed != inputs[1]) and self._phase == STEPPING:
            self._feed_through()
        try:
            if self._initialized:
                getters = self._real_getters
                values = []  # a loop, not a comprehension: Python 3.11 makes a frame for each of those
                for vr in vrs:
                    values.append(getters[vr]())
                if math.isfinite(sum(values)):  # one test for all (a sum of finite values may still overflow)
                    return values
                return self._refuse_non_finite(vrs, values)
        except Exception:  # noqa: BLE001 - an unknown reference, or a bug the checked path logs
            pass
        values = self._checked_values(vrs, Real, "a Real", float)
        return values if math.isfinite(sum(values)) else self._refuse_non_finite(vrs, values)

    def _refuse_non_finite(self, vrs, values):
        """The values of a getReal, with an error log (the launcher's fmi2Error) for the first one that
        is not finite: never OK with inf or NaN, as in the native runtime (huge but finite inputs can
        drive an energy past the range of a double)."""
        for vr, value in zip(vrs, values):
            if not math.isfinite(value):
                name = self.vars[vr].name if vr in self.vars else str(vr)
                self.log(
                    f"{name} is not finite ({value}) at pinion_torque = {self.pinion_torque:g} N.m and gear_speed = "
                    f"{self.gear_speed:g} rad/s (beyond what a double represents); the values are returned with Error",
                    Fmi2Status.error,
                )
                break
        return values

    def get_integer(self, vrs):
        try:
            if self._initialized:
                getters = self._integer_getters
                values = []
                for vr in vrs:
                    values.append(getters[vr]())
                return values
        except Exception:  # noqa: BLE001
            pass
        return self._checked_values(vrs, Integer, "an Integer", int)

    @never_raises(lambda self, vrs, kind, type_name, convert: [0] * len(vrs))
    def _checked_values(self, vrs, kind, type_name, convert):
        return self._values(vrs, kind, type_name, convert)

    @never_raises(zeros)
    def get_boolean(self, vrs):
        return self._values(vrs, Boolean, "a Boolean", bool)

    @never_raises(lambda self, vrs: [""] * len(vrs))
    def get_string(self, vrs):
        if vrs:
            self.log("this FMU has no String variables; empty strings are returned", Fmi2Status.error)
        return [""] * len(vrs)

    # ---------------------------------------------------------------- model description
    def to_xml(self, model_options=None):
        from xml.etree.ElementTree import Element, SubElement

        root = super().to_xml(model_options if model_options is not None else {})
        root.attrib.pop("generationDateAndTime", None)  # keeps the build deterministic
        units = Element("UnitDefinitions")
        for name, base in UNITS.items():
            unit = SubElement(units, "Unit", name=name)
            SubElement(unit, "BaseUnit", {k: str(v) for k, v in base.items()})
        children = list(root)
        position = next(i for i, c in enumerate(children) if c.tag == "CoSimulation") + 1
        root.insert(position, units)
        ranges = {row[0]: row[6:8] for row in slave_rows(self._data) if row[6:8] != (None, None)}
        for sv in root.find("ModelVariables"):
            bounds = ranges.get(sv.get("name"))
            if bounds is not None:
                typed = sv[0]
                for key, value in zip(("min", "max"), bounds):
                    if value is not None:
                        typed.set(key, repr(float(value)) if typed.tag == "Real" else str(int(value)))
        index = {v.name: i + 1 for i, v in enumerate(self.vars.values())}
        structure = root.find("ModelStructure")
        for unknown in structure.find("Outputs"):
            name = list(self.vars.values())[int(unknown.get("index")) - 1].name
            inputs = sorted(index[k] for k in DEPENDENCIES.get(name, ()) if k in ("pinion_torque", "gear_speed"))
            unknown.set("dependencies", " ".join(str(i) for i in inputs))
        # The outputs are computed from the inputs and parameters (as the native FMU declares them):
        # initial="calculated", no start value (PythonFMU writes "exact" with the value at the
        # default parameters, a promise broken as soon as one changes), each an initial unknown
        # that may depend on every known (no dependencies attribute).
        initial = SubElement(structure, "InitialUnknowns")
        for position, sv in enumerate(root.find("ModelVariables"), start=1):
            if sv.get("causality") == "output":
                sv.set("initial", "calculated")
                sv[0].attrib.pop("start", None)
                SubElement(initial, "Unknown", index=str(position))
        return root
