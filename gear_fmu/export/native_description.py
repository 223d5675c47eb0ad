"""The native FMU's model description: ``modelDescription.xml`` for FMI 2.0 and 3.0 (Model Exchange and
co-simulation), and FMI 3.0's ``buildDescription.xml``.

Everything comes from the one variable table (``gear_fmu.export.variables``): the variables, their
units and display units, the states with their derivatives and nominals, the event indicators and
the dependencies of ModelStructure. The same tables give the same bytes.
"""

from __future__ import annotations

import math
from xml.etree.ElementTree import Element, SubElement, indent, tostring

import numpy as np

from gear_fmu.export.native_sources import GENERATION_TOOL, SOURCES
from gear_fmu.export.variables import (
    DEPENDENCIES,
    DERIVATIVES,
    DISPLAY_UNITS,
    EVENT_INDICATORS,
    STATE_NOMINALS,
    STATES,
    TIME_VALUE_REFERENCE,
    UNITS,
    Variable,
    native_variables,
)

__all__ = ["model_description", "build_description", "state_nominals", "VENDOR_TOOL", "MAX_INPUT_DERIVATIVE_ORDER"]


def _number(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    return repr(float(value))


def _unit_definitions(parent: Element, used: set[str]) -> None:
    units = SubElement(parent, "UnitDefinitions")
    for name, base in UNITS.items():
        if name not in used:
            continue
        unit = SubElement(units, "Unit", name=name)
        SubElement(unit, "BaseUnit", {k: str(v) for k, v in base.items()})
        for display, factor in DISPLAY_UNITS.get(name, {}).items():
            SubElement(unit, "DisplayUnit", name=display, factor=repr(factor))


VENDOR_TOOL = "gear-fmu"
MAX_INPUT_DERIVATIVE_ORDER = 2  # fmi2SetRealInputDerivatives: orders 1 and 2 (gearmesh.c, companion.c)


def _vendor_annotations(parent: Element, fmi_version: int) -> None:
    """FMI 2.0 declares ``canInterpolateInputs`` but not the highest order of input derivative an
    FMU takes; ours goes in a tool annotation (``gear_fmu.fmu_info.input_derivative_order`` reads it).
    FMI 3.0 has no input derivatives."""
    if fmi_version != 2:
        return
    tool = SubElement(SubElement(parent, "VendorAnnotations"), "Tool", name=VENDOR_TOOL)
    SubElement(tool, "InputDerivatives", maxOrder=str(MAX_INPUT_DERIVATIVE_ORDER))


def _log_categories(parent: Element) -> None:
    cats = SubElement(parent, "LogCategories")
    for name, text in (
        ("logStatusWarning", "Messages with a warning status."),
        ("logStatusDiscard", "Messages with a discard status (refused steps)."),
        ("logStatusError", "Messages with an error status."),
        ("logStatusFatal", "Messages with a fatal status (never used by this FMU)."),
        ("logAll", "All messages."),
    ):
        SubElement(cats, "Category", name=name, description=text)


def _type_attributes(var: Variable) -> dict[str, str]:
    attrs: dict[str, str] = {}
    if var.unit:
        attrs["unit"] = var.unit
    if var.display_unit:
        attrs["displayUnit"] = var.display_unit
    if var.min is not None:
        attrs["min"] = _number(var.min)
    if var.max is not None:
        attrs["max"] = _number(var.max)
    if var.start is not None:
        attrs["start"] = _number(var.start)
    return attrs


def _root(
    fmi_version: int, model_name: str, token: str, description: str, indicators: int = len(EVENT_INDICATORS)
) -> Element:
    attrs = {
        "fmiVersion": "2.0" if fmi_version == 2 else "3.0",
        "modelName": model_name,
        ("guid" if fmi_version == 2 else "instantiationToken"): token,
        "description": description,
        "author": "gear-fmu",
        "version": "0.1.0",
        "license": "MIT",
        "generationTool": GENERATION_TOOL,
        "variableNamingConvention": "structured",
    }
    if fmi_version == 2:
        attrs["numberOfEventIndicators"] = str(indicators)
    return Element("fmiModelDescription", attrs)


def _interfaces(root: Element, model_identifier: str, fmi_version: int) -> None:
    """The ModelExchange and CoSimulation elements: one binary serves both interfaces."""
    common = {
        "modelIdentifier": model_identifier,
        "needsExecutionTool": "false",
        "canBeInstantiatedOnlyOncePerProcess": "false",
    }
    if fmi_version == 2:
        state = {
            "canNotUseMemoryManagementFunctions": "true",
            "canGetAndSetFMUstate": "true",
            "canSerializeFMUstate": "true",
        }
        me = SubElement(
            root,
            "ModelExchange",
            {**common, "completedIntegratorStepNotNeeded": "false", **state, "providesDirectionalDerivative": "true"},
        )
        cosim = SubElement(
            root,
            "CoSimulation",
            {
                **common,
                "canHandleVariableCommunicationStepSize": "true",
                "canInterpolateInputs": "true",  # first-order input derivatives (advance_ramp)
                "maxOutputDerivativeOrder": "0",
                "canRunAsynchronuously": "false",
                **state,
                "providesDirectionalDerivative": "false",
            },
        )
        for element in (me, cosim):
            files = SubElement(element, "SourceFiles")
            for name in SOURCES[2]:
                SubElement(files, "File", name=name)
        return
    state = {"canGetAndSetFMUState": "true", "canSerializeFMUState": "true"}
    SubElement(
        root,
        "ModelExchange",
        {
            **common,
            **state,
            "providesDirectionalDerivatives": "true",
            "providesAdjointDerivatives": "false",
            "needsCompletedIntegratorStep": "true",
            "providesEvaluateDiscreteStates": "false",
        },
    )
    SubElement(
        root,
        "CoSimulation",
        {
            **common,
            **state,
            "providesDirectionalDerivatives": "false",
            "canHandleVariableCommunicationStepSize": "true",
            "maxOutputDerivativeOrder": "0",
            "hasEventMode": "false",
            "providesIntermediateUpdate": "false",
            "canReturnEarlyAfterIntermediateUpdate": "false",
        },
    )


def state_nominals(tables: dict) -> dict[str, float]:
    """The states' nominal magnitudes at the FMU's start values, as an instance returns them from
    getNominalsOfContinuousStates (gearmesh.c's gm_get_nominals): the static deflection
    q = max(1e-6 m, b + |T| / (R_bp K0)) [m] at the nominal torque, its rate at the natural frequency
    sqrt(K0 / m_e) q [m/s] (the default mass_model "paper"), and 1 for the phase and the energies.
    K0 is the ETC table's mean stiffness interpolated linearly in |T|, as the runtime does."""
    torque = abs(float(tables["nominal_torque"]))
    k0 = max(float(np.interp(torque, tables["torque"], tables["etc"]["mean"])), 1.0)
    q = max(1e-6, float(tables["half_backlash"]) + torque / float(tables["base_radius_pinion"]) / k0)
    out = dict(STATE_NOMINALS)
    out.update(dte=q, velocity_state=math.sqrt(k0 / float(tables["equivalent_mass"])) * q)
    return out


def model_description(tables: dict, model_identifier: str, token: str, fmi_version: int) -> bytes:
    """The ``modelDescription.xml`` of a native build (UTF-8 bytes, deterministic): Model Exchange
    and co-simulation, with the states, their derivatives and the event indicators of
    ``gear_fmu.export.variables``."""
    if fmi_version not in (2, 3):
        raise ValueError(f"fmi_version must be 2 or 3 (got {fmi_version})")
    vars_ = native_variables(tables)
    nominals = state_nominals(tables)
    description = (
        "Spur-gear mesh with load-dependent extended tooth contact (Zheng et al. 2022), backlash, damping; "
        f"pair {tables['pair']}; native runtime, Model Exchange and co-simulation"
    )
    root = _root(fmi_version, model_identifier, token, description)
    _interfaces(root, model_identifier, fmi_version)
    _unit_definitions(root, {v.unit for v in vars_ if v.unit} | ({"s"} if fmi_version == 3 else set()))
    _log_categories(root)
    SubElement(root, "DefaultExperiment", startTime="0.0", stopTime="0.1", stepSize="0.0001")
    _vendor_annotations(root, fmi_version)
    model_vars = SubElement(root, "ModelVariables")
    if fmi_version == 2:
        _fmi2_variables(root, model_vars, vars_, nominals)
    else:
        _fmi3_variables(root, model_vars, vars_, nominals)
    indent(root, space="  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + tostring(root, encoding="utf-8", xml_declaration=False) + b"\n"


def _variable_attributes(var: Variable) -> dict[str, str]:
    """The attributes every FMI version gives a variable: name, value reference, description,
    causality, variability and, where it has one, initial."""
    attrs = {
        "name": var.name,
        "valueReference": str(var.value_reference),
        "description": var.description,
        "causality": var.causality,
        "variability": var.variability,
    }
    if var.initial:
        attrs["initial"] = var.initial
    return attrs


def _fmi2_variables(root: Element, model_vars: Element, vars_: tuple[Variable, ...], nominals: dict) -> None:
    """FMI 2.0's ScalarVariables (a derivative names its state by index) and ModelStructure: the
    outputs and derivatives with their dependencies, and the initial unknowns."""
    derivative_of = {der: state for state, der in DERIVATIVES.items()}
    index = {v.name: i + 1 for i, v in enumerate(vars_)}
    for var in vars_:
        attrs = _variable_attributes(var)
        sv = SubElement(model_vars, "ScalarVariable", attrs)
        type_attrs = _type_attributes(var)
        if var.name in derivative_of:
            type_attrs["derivative"] = str(index[derivative_of[var.name]])
        if var.name in nominals:
            type_attrs["nominal"] = repr(nominals[var.name])
        SubElement(sv, var.type, type_attrs)

    def deps2(name: str) -> dict[str, str]:
        if name not in DEPENDENCIES:
            return {}
        return {"dependencies": " ".join(str(i) for i in sorted(index[k] for k in DEPENDENCIES[name]))}

    structure = SubElement(root, "ModelStructure")
    outputs = SubElement(structure, "Outputs")
    for var in vars_:
        if var.causality == "output":
            SubElement(outputs, "Unknown", {"index": str(index[var.name]), **deps2(var.name)})
    derivatives = SubElement(structure, "Derivatives")
    for state in STATES:
        SubElement(derivatives, "Unknown", {"index": str(index[DERIVATIVES[state]]), **deps2(DERIVATIVES[state])})
    initial = SubElement(structure, "InitialUnknowns")
    unknown = {v.name for v in vars_ if v.causality == "output"} | set(STATES) | set(DERIVATIVES.values())
    for i in sorted(index[name] for name in unknown):
        SubElement(initial, "Unknown", index=str(i))


def _fmi3_variables(root: Element, model_vars: Element, vars_: tuple[Variable, ...], nominals: dict) -> None:
    """FMI 3.0's variables (the independent time first; a derivative names its state by value
    reference) and ModelStructure: outputs, state derivatives, initial unknowns, event indicators."""
    derivative_of = {der: state for state, der in DERIVATIVES.items()}
    by_name = {v.name: v for v in vars_}
    SubElement(
        model_vars,
        "Float64",
        name="time",
        valueReference=str(TIME_VALUE_REFERENCE),
        causality="independent",
        variability="continuous",
        description="Simulation time",
        unit="s",
    )
    fmi3_type = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
    for var in vars_:
        attrs = _variable_attributes(var)
        attrs.update(_type_attributes(var))
        if var.name in derivative_of:
            attrs["derivative"] = str(by_name[derivative_of[var.name]].value_reference)
        if var.name in nominals:
            attrs["nominal"] = repr(nominals[var.name])
        SubElement(model_vars, fmi3_type[var.type], attrs)

    def deps3(name: str) -> dict[str, str]:
        if name not in DEPENDENCIES:
            return {}
        refs = sorted(by_name[k].value_reference for k in DEPENDENCIES[name])
        return {"dependencies": " ".join(str(r) for r in refs)}

    structure = SubElement(root, "ModelStructure")
    for var in vars_:
        if var.causality == "output":
            SubElement(structure, "Output", {"valueReference": str(var.value_reference), **deps3(var.name)})
    for state in STATES:
        der = by_name[DERIVATIVES[state]]
        SubElement(
            structure, "ContinuousStateDerivative", {"valueReference": str(der.value_reference), **deps3(der.name)}
        )
    unknown = {v.name for v in vars_ if v.causality == "output"} | set(STATES) | set(DERIVATIVES.values())
    for var in vars_:
        if var.name in unknown:
            SubElement(structure, "InitialUnknown", valueReference=str(var.value_reference))
    for name in EVENT_INDICATORS:
        SubElement(structure, "EventIndicator", valueReference=str(by_name[name].value_reference))


def build_description(model_identifier: str) -> bytes:
    """FMI 3.0 ``sources/buildDescription.xml``: the C99 sources and the math library."""
    root = Element("fmiBuildDescription", fmiVersion="3.0")
    config = SubElement(root, "BuildConfiguration", modelIdentifier=model_identifier)
    files = SubElement(config, "SourceFileSet", language="C99")
    for name in SOURCES[3]:
        SubElement(files, "SourceFile", name=name)
    SubElement(config, "Library", name="m", external="true", description="the C math library (-lm on POSIX)")
    indent(root, space="  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + tostring(root, encoding="utf-8") + b"\n"
