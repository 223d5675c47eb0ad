"""SSP 1.0 archives of a :class:`gear_fmu.systems.system.System`: the system structure, the FMUs, the parameters.

An archive holds ``SystemStructure.ssd`` (the components with their connectors, the connections
and the default experiment), ``resources/<component>.fmu`` and ``resources/<component>.ssv`` (the
start values of each component, bound to it by an ``ssd:ParameterBinding``). Both masters load it:

* libcosim: ``CosimExecution.from_ssp_file(path, step_size)`` reads the structure and the
  parameter bindings itself (:func:`gear_fmu.systems.system.run_libcosim` with ``ssp=path``);
* fmpy: ``fmpy.ssp.simulation.simulate_ssp`` reads the structure but not the bindings (fmpy 0.3
  leaves them out), so :func:`fmpy_parameter_set` reads the archive's ``.ssv`` files into the
  parameter set it takes. fmpy's SSP master starts every connection at 0 for the first step (our
  masters start from the source's initial value), so its trajectory differs in the first step and
  agrees once that transient has died out.

The SSD validates against the SSP 1.0 schema that fmpy ships.
"""

from __future__ import annotations

import zipfile
from pathlib import Path
from xml.etree.ElementTree import Element, SubElement, tostring

from gear_fmu.systems.system import System

__all__ = ["write_ssp", "fmpy_parameter_set", "run_fmpy_ssp"]

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"


def _qualified(prefix: str, name: str) -> str:
    return f"{prefix}:{name}"


def _value_element(parent, value, namespace: str):
    if isinstance(value, bool):
        raise TypeError("Boolean start values are not written to SSP (fmpy 0.3 cannot read them back)")
    if isinstance(value, int):
        return SubElement(parent, _qualified(namespace, "Integer"), value=str(value))
    return SubElement(parent, _qualified(namespace, "Real"), value=repr(float(value)))


def _xml(root: Element) -> bytes:
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + tostring(root, encoding="utf-8")


def _parameter_set(name: str, parameters) -> bytes:
    root = Element("ssv:ParameterSet", {"xmlns:ssv": SSV, "version": "1.0", "name": name})
    params = SubElement(root, "ssv:Parameters")
    for key, value in parameters.items():
        p = SubElement(params, "ssv:Parameter", name=key)
        _value_element(p, value, "ssv")
    return _xml(root)


def _variables(fmu: Path) -> dict:
    from fmpy import read_model_description

    return {v.name: v for v in read_model_description(str(fmu)).modelVariables}


def write_ssp(system: System, path: Path | str, stop_time: float, step: float) -> Path:
    """Write ``system`` as an SSP 1.0 archive at ``path``; returns the path.

    Every component gets connectors for its connected inputs and outputs and for the parameters
    it is given, with their units, and a parameter binding to its ``.ssv``. ``step`` is recorded as
    a fixed-step master annotation for tools that read it; both masters here take it explicitly.
    """
    path = Path(path)
    if path.suffix != ".ssp":
        raise ValueError(f"an SSP archive ends in .ssp (got {path.name})")
    root = Element(
        "ssd:SystemStructureDescription",
        {"xmlns:ssd": SSD, "xmlns:ssc": SSC, "xmlns:ssv": SSV, "name": system.name, "version": "1.0"},
    )
    ssd_system = SubElement(root, "ssd:System", name=system.name)
    elements = SubElement(ssd_system, "ssd:Elements")
    files: dict[str, bytes] = {}
    for comp in system.components:
        variables = _variables(comp.fmu)
        element = SubElement(
            elements,
            "ssd:Component",
            name=comp.name,
            source=f"resources/{comp.name}.fmu",
            type="application/x-fmu-sharedlibrary",
        )
        connectors = SubElement(element, "ssd:Connectors")
        names = {k.input: "input" for k in system.connections if k.target == comp.name}
        names.update({k.output: "output" for k in system.connections if k.source == comp.name})
        for key in comp.parameters:
            names.setdefault(key, "parameter" if variables[key].causality == "parameter" else variables[key].causality)
        for key, kind in names.items():
            var = variables[key]
            connector = SubElement(connectors, "ssd:Connector", name=key, kind=kind)
            kind_tag = {"Real": "Real", "Integer": "Integer", "Boolean": "Boolean"}.get(var.type, "Real")
            attrs = {"unit": var.unit} if kind_tag == "Real" and getattr(var, "unit", None) else {}
            SubElement(connector, f"ssc:{kind_tag}", attrs)
        if comp.parameters:
            bindings = SubElement(element, "ssd:ParameterBindings")
            SubElement(bindings, "ssd:ParameterBinding", source=f"resources/{comp.name}.ssv")
            files[f"resources/{comp.name}.ssv"] = _parameter_set(comp.name, comp.parameters)
    connections = SubElement(ssd_system, "ssd:Connections")
    for k in system.connections:
        SubElement(
            connections,
            "ssd:Connection",
            startElement=k.source,
            startConnector=k.output,
            endElement=k.target,
            endConnector=k.input,
        )
    SubElement(root, "ssd:DefaultExperiment", startTime="0.0", stopTime=repr(float(stop_time)))
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".part")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("SystemStructure.ssd", _xml(root))
        for comp in system.components:
            zf.write(comp.fmu, f"resources/{comp.name}.fmu")
        for name, data in files.items():
            zf.writestr(name, data)
    tmp.replace(path)
    return path


def fmpy_parameter_set(ssp: Path | str):
    """The archive's component parameter sets as one fmpy ``ParameterSet`` named ``component.variable``."""
    from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd, read_ssv

    ssd = read_ssd(str(ssp))
    merged = ParameterSet(name="bindings")
    with zipfile.ZipFile(ssp) as zf:
        names = set(zf.namelist())
    for comp in ssd.system.elements:
        source = f"resources/{comp.name}.ssv"
        if source not in names:
            continue
        for p in read_ssv(str(ssp), source).parameters:
            merged.parameters.append(Parameter(name=f"{comp.name}.{p.name}", type=p.type, value=p.value))
    return merged


def run_fmpy_ssp(ssp: Path | str, stop_time: float, step: float):
    """Simulate an archive with fmpy's SSP master (its structured result array)."""
    from fmpy.ssp.simulation import simulate_ssp

    return simulate_ssp(str(ssp), stop_time=stop_time, step_size=step, parameter_set=fmpy_parameter_set(ssp))
