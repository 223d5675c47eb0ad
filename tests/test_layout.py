"""The house's layout, read from its own imports with ``ast``: no import cycle, no import up a floor.

Every ``import`` and ``from ... import`` in the packages ``model`` and ``gear_fmu`` is an edge,
those inside functions too (a deferred import still ties the two modules together). A package's
``__init__`` is a module of its own: ``from model import load_pair`` depends on the package's face,
which depends on ``model.pairfile``. The floors, from the bottom:

* ``model``, the physics, imports nothing of ``gear_fmu``;
* ``gear_fmu.runtime``, what runs inside a Python FMU, imports nothing of ``gear_fmu`` but itself
  and ``gear_fmu.export.variables`` (whose tables the build writes into the slave as literals);
* the rest of ``gear_fmu`` may import both, and must hold no cycle.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("model", "gear_fmu")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for package in PACKAGES for p in sorted((ROOT / package).rglob("*.py"))}


def _target(name: str, known: set[str]) -> str | None:
    """The module of ours that ``name`` (a dotted import target) resolves to, or None (not ours)."""
    while name and name not in known:
        name = name.rpartition(".")[0]
    return name or None


def import_graph() -> dict[str, set[str]]:
    """{module: the modules of ours it imports}, over every import statement of each module."""
    modules = _modules()
    known = set(modules)
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        edges: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    anchor = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                    base = ".".join(anchor + ([base] if base else []))
                # "from pkg import sub" imports the submodule when there is one, else the package
                targets = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in known else base for alias in node.names]
            for target in targets:
                resolved = _target(target, known)
                if resolved is not None and resolved != name:
                    edges.add(resolved)
        graph[name] = edges
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_the_cycle_finder_finds_a_cycle_and_only_that():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a", "d"}, "d": set(), "e": {"d"}}
    assert cycles(graph) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_the_graph_sees_relative_deferred_and_package_imports():
    graph = import_graph()
    assert "gear_fmu.export.build" in graph["gear_fmu.export.cache"]  # from .build import ... at the top
    assert "gear_fmu.systems.me_host" in graph["gear_fmu.systems.system"]  # from .me_host import ... inside a function
    assert "model" in graph["gear_fmu.export.build"]  # from model import ...: the package's face
    assert "model.pairfile" in graph["model"]


def test_no_import_cycle_in_the_whole_tree():
    assert cycles(import_graph()) == []


def test_no_import_runs_up_a_floor():
    graph = import_graph()
    up = sorted((a, b) for a, targets in graph.items() for b in targets
                if (a.startswith("model") and b.startswith("gear_fmu"))
                or (a.startswith("gear_fmu.runtime") and b.startswith("gear_fmu")
                    and not b.startswith("gear_fmu.runtime") and b != "gear_fmu.export.variables"))
    assert up == []


def test_the_native_models_units_call_only_those_below_them():
    """The gear-mesh model's C units (native_export.MODEL_UNITS) in their floors, gm_internal.h's
    order: gm_tables.c, gearmesh.c, gm_exchange.c, gm_step.c, gm_variables.c, gm_validate.c (and
    gm_state.c, which every model shares, beside them). A unit may call a gm_ function defined in a
    unit below its own, never one above or on its floor: no cycle among them. The functions are
    read from the sources: a definition starts a line with its return type, a call is the name and
    a parenthesis anywhere else."""
    import re

    from gear_fmu.export.native_sources import MODEL_UNITS

    floors = ["gm_tables.c", "gearmesh.c", "gm_exchange.c", "gm_step.c", "gm_variables.c", "gm_validate.c"]
    assert set(MODEL_UNITS) == set(floors) | {"gm_state.c"}
    native = ROOT / "gear_fmu" / "native"
    sources = {unit: native.joinpath(unit).read_text() for unit in MODEL_UNITS}
    definition = re.compile(r"^(?:const )?[a-z_]+ \**\(?\**(gm_\w+)\(", re.M)
    defined = {name: unit for unit, text in sources.items() for name in definition.findall(text)}
    assert {"gm_coefficient_table", "gm_take_inputs", "gm_me_evaluate", "gm_do_step", "gm_settable"} <= set(defined)
    for unit in floors:
        text = definition.sub("", sources[unit])  # the unit's own definitions are not calls
        for name in set(re.findall(r"\b(gm_\w+)\(", text)):
            home = defined.get(name)
            if home is None or home == unit or home == "gm_state.c":
                continue
            assert floors.index(home) < floors.index(unit), f"{unit} calls {name} of {home}, a floor above"
