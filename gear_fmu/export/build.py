"""The exporter: a gear pair -> coefficient tables -> a co-simulation FMU.

    python build_fmu.py PAIR [-o FILE.fmu] [--torque-range MIN MAX] [--torques N]
                             [--runtime python|native] [--fmi 2|3] [--source-only]
    gear-fmu build PAIR ...

Two runtimes share the tables, the variables and the integrator algorithm:

* ``python`` (the default and the reference): a PythonFMU 0.7 slave, FMI 2.0, which runs in the
  host's Python with numpy (and numba when present);
* ``native``: plain C99 compiled at build time (``gear_fmu.export.native_export``), FMI 2.0 or 3.0, with
  its sources inside the FMU; it needs nothing at run time.

For the Python runtime (``gear_fmu.export.python_export``):
The mesh-stiffness Fourier content is computed at build time over a torque grid, with and without
extended tooth contact, and embedded as ``resources/<module>_tables.json``. The FMU carries only its
run-time code: the slave, the kernel and pythonfmu's own loader. Module and model names derive from
the pair and a hash of the tables, so FMUs of different pairs load side by side in one process, and
the same input gives the same model description and tables.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import re
import sys
import tempfile
import uuid
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gear_fmu.export.python_export import build_python_fmu, installed_builder
from gear_fmu.export.table_format import json_tables
from model import GearPair, ModelOptions, build_model, stiffness_table
from model.geometry import body_inertia, half_backlash

__all__ = [
    "FmuSpec",
    "fmu_tables",
    "build_fmu",
    "default_torque_range",
    "DEFAULT_TORQUE_RANGE",
    "DEFAULT_TORQUES",
    "DEFAULT_RANGE_TORQUES",
    "DefaultTable",
    "default_table",
    "RUNTIMES",
]

DEFAULT_TORQUE_RANGE = (10.0, 200.0)
DEFAULT_TORQUES = 20  # points of a table whose range is given
DEFAULT_RANGE_TORQUES = 100  # points of the default table, which spans two decades (default_table)
TABLE_HARMONICS = 8
FORMAT = 3  # 2: the body inertias J_p, J_g (the pinion mass model); 3: the unloaded transmission error
# Knots per mesh cycle of a hunting-period FMU's tables (model.hunting.band_limited_knots): with 32, the
# Hermite interpolants reproduce the band-limited series (mesh order 8) to 4e-4 of K0 in K_m and 6 nm in
# the STE on B-1.37 (tests/test_hunting_fmu.py), at 5 doubles per knot per torque and ETC setting.
KNOTS_PER_CYCLE = 32
# The largest hunting tables a build writes: 2 ETC settings x torques x 32 L knots x 5 doubles. B-1.37
# (L = 50) takes 2.56 MB at 20 torques; 17/23 teeth (L = 391) 20 MB. Beyond this an FMU gets unwieldy.
MAX_HUNTING_TABLE_BYTES = 64_000_000
RUNTIMES = ("python", "native")
PORTS = ("torque", "coupling")  # build_fmu's layouts


@dataclass(frozen=True)
class FmuSpec:
    """What an FMU build produced."""

    path: Path
    model_name: str
    module_name: str
    tables: dict
    runtime: str = "python"
    fmi_version: int = 2
    kernel_library: bool = False  # python runtime: the kernel is compiled into the FMU as a C library
    platforms: tuple[str, ...] = ()  # the platform tuples with a compiled binary (native) or kernel library (python)
    launcher: str = ""  # python runtime: what binaries/linux64 holds (gear-fmu's launcher or PythonFMU's alone)


def _slug(name: str) -> str:
    slug = re.sub(r"[^0-9A-Za-z]+", "_", name).strip("_")
    if not slug or slug[0].isdigit():
        slug = "P_" + slug
    return slug


def fmu_tables(
    pair: GearPair,
    torque_range=DEFAULT_TORQUE_RANGE,
    torques: int = DEFAULT_TORQUES,
    points: int = 100,
    foundation: str = "series",
) -> dict:
    """Coefficient tables of a pair, ready to embed (JSON-serialisable, deterministic).

    Mean stiffness K0 and the harmonics as K_n cos(psi_n), K_n sin(psi_n), for n = 1..8, on a
    uniform grid of ``torques`` values over ``torque_range`` [N.m], with and without ETC, and the
    same Fourier content of the unloaded transmission error epsilon [m] (``ute_*``).
    ``foundation="sainsot"`` uses the polynomial foundation instead of the ring series.

    A pair with per-tooth deviations, run-out, a spall or a crack repeats only over its hunting
    period of L = lcm(z_p, z_g) mesh cycles: its tables add ``hunting`` = {"cycles": L,
    "knots_per_cycle": M, "etc": array, "no_etc": array}, each array (torques, M L, 5) with K_m and
    epsilon band-limited to mesh order 8 and their derivatives at the knots
    (:func:`model.hunting.band_limited_knots`, the layout of kernel.py's KNOT_VALUES), from
    :func:`model.hunting.hunting_period` at each torque. The Fourier block then holds the
    mesh-synchronous part of the same data (:func:`model.hunting.mesh_synchronous_content`: its K0
    sets the damping and the sub-step limit); its extended contact ratio is the nominal teeth's.
    """
    hunting = pair.pinion.deviates or pair.gear.deviates
    if hunting:
        from model.hunting import hunting_cycles

        size = 2 * torques * KNOTS_PER_CYCLE * hunting_cycles(pair.pinion.teeth, pair.gear.teeth) * 5 * 8
        if size > MAX_HUNTING_TABLE_BYTES:
            raise ValueError(
                f"the hunting-period tables of {pair.pinion.teeth}/{pair.gear.teeth} teeth at {torques} torques would "
                f"take {size / 1e6:.0f} MB (limit {MAX_HUNTING_TABLE_BYTES / 1e6:.0f} MB): build with fewer --torques"
            )
    lo, hi = (float(v) for v in torque_range)
    if not (0.0 < lo < hi):
        raise ValueError(f"--torque-range MIN MAX needs 0 < MIN < MAX N.m (got {lo}, {hi})")
    if not 2 <= torques <= 200:
        raise ValueError(f"--torques must be in [2, 200] (got {torques})")
    grid = np.linspace(lo, hi, torques)
    out = {
        "format": FORMAT,
        "pair": pair.name,
        **({"pair_file": pair.source_file} if pair.source_file else {}),
        "torque": grid.tolist(),
        "harmonics": TABLE_HARMONICS,
        "foundation": foundation,
    }
    with_etc = build_model(pair, ModelOptions(etc=True, foundation=foundation))
    # The foundation series does not depend on ETC: the second table reuses the first model's.
    without_etc = dataclasses.replace(with_etc, options=dataclasses.replace(with_etc.options, etc=False))
    for key, model in (("etc", with_etc), ("no_etc", without_etc)):
        table = stiffness_table(model, grid, points=points, harmonics=TABLE_HARMONICS)
        out[key] = {
            "mean": table.mean_stiffness.tolist(),
            "cos": table.cosine.tolist(),
            "sin": table.sine.tolist(),
            "extended_contact_ratio": table.extended_contact_ratio.tolist(),
            # the unloaded transmission error epsilon(x) [m] (model.mesh.unloaded_transmission_error)
            "ute_mean": table.ute_mean.tolist(),
            "ute_cos": table.ute_cosine.tolist(),
            "ute_sin": table.ute_sine.tolist(),
        }
        if hunting:
            knots, loose = _hunting_tables(model, grid, points, out[key])
            block = out.setdefault("hunting", {"knots_per_cycle": KNOTS_PER_CYCLE})
            block[key] = knots
            if key == "etc" and loose:
                raise ValueError(
                    f"no tooth pair carries the load at {loose} of the hunting period's positions, even with "
                    "extended contact: the spall leaves the mesh without contact (shorten spall_diameters)"
                )
            if key == "no_etc":
                block["loose_without_etc"] = loose
    if hunting:
        out["hunting"]["cycles"] = hunting_cycles(pair.pinion.teeth, pair.gear.teeth)
    mesh = model.mesh
    out.update(
        equivalent_mass=table.equivalent_mass,
        pinion_inertia=body_inertia(mesh.pinion, pair.density, pair.face_width),
        gear_inertia=body_inertia(mesh.gear, pair.density, pair.face_width),
        base_radius_pinion=mesh.pinion.base_radius,
        base_radius_gear=mesh.gear.base_radius,
        teeth_pinion=pair.pinion.teeth,
        teeth_gear=pair.gear.teeth,
        module=pair.module,
        damping_ratio=pair.damping_ratio,
        half_backlash=half_backlash(pair),
        nominal_torque=float(min(max(170.0, lo), hi)),
        involute_contact_ratio=mesh.contact_ratio,
    )
    return out


def _hunting_tables(model, grid, points: int, block: dict) -> tuple[np.ndarray, int]:
    """The hunting-period knots (torques, M L, 5) of one ETC setting and the most positions of a
    torque at which no pair carries the load; its mesh-synchronous Fourier content is written into
    ``block`` (see ``fmu_tables``)."""
    from model.hunting import band_limited_knots, hunting_period, mesh_synchronous_content

    knots, loose = [], 0
    columns: dict[str, list] = {"mean": [], "cos": [], "sin": [], "ute_mean": [], "ute_cos": [], "ute_sin": []}
    for torque in grid:
        period = hunting_period(model, float(torque), points=points)  # K_m = 0 where no pair is loaded (below)
        epsilon = _bridged(period.unloaded_transmission_error, period.mesh_stiffness)
        loose = max(loose, period.unloaded_positions)
        k = band_limited_knots(period.mesh_stiffness, period.cycles, TABLE_HARMONICS, KNOTS_PER_CYCLE)
        e = band_limited_knots(epsilon, period.cycles, TABLE_HARMONICS, KNOTS_PER_CYCLE)
        knots.append(np.column_stack([k[:, 0], k[:, 1], e[:, 0], e[:, 1], e[:, 2]]))
        for prefix, values in (("", period.mesh_stiffness), ("ute_", epsilon)):
            mean, cos, sin = mesh_synchronous_content(values, period.cycles, TABLE_HARMONICS)
            columns[prefix + "mean"].append(mean)
            columns[prefix + "cos"].append(cos.tolist())
            columns[prefix + "sin"].append(sin.tolist())
    block.update(columns)
    return np.ascontiguousarray(knots, dtype=float), loose


def _bridged(epsilon: np.ndarray, stiffness: np.ndarray) -> np.ndarray:
    """epsilon with the positions where no pair carries load (K_m = 0) bridged linearly from their
    neighbours over the period.

    Without ETC a spall in single contact leaves no pair in its theoretical interval: the mesh
    carries nothing there (K_m = 0, a free flight of the DTE at full load until the next pair's
    interval starts), and epsilon = Delta - W / K_m is undefined. The band-limited K_m rings below
    zero around such a gap, so an FMU whose tables have one refuses etc_enabled = false
    (``loose_without_etc``); the bridge only keeps that table finite.
    """
    flat = np.asarray(epsilon, dtype=float).ravel().copy()
    loose = ~(np.asarray(stiffness).ravel() > 0.0) | ~np.isfinite(flat)
    if loose.any():
        index = np.arange(flat.size)
        period = flat.size
        good = index[~loose]
        flat[loose] = np.interp(index[loose], good, flat[good], period=period)
    return flat.reshape(np.shape(epsilon))


def round_down(value: float, digits: int = 3) -> float:
    """``value`` > 0 cut (never rounded up) to ``digits`` significant digits: 50.247 -> 50.2, 100.6 -> 100."""
    scale = 10.0 ** (math.floor(math.log10(value)) - digits + 1)
    return math.floor(value / scale) * scale


@dataclass(frozen=True)
class DefaultTable:
    """The stiffness table a pair's FMU is built with when none is asked for (``default_table``)."""

    torque_range: tuple[float, float]  # |T| [N m]
    torques: int  # grid points
    reason: str  # why the top is where it is, for the build's output


def default_table(pair: GearPair, covering: float | None = None) -> DefaultTable:
    """The stiffness table [N m] of a pair's FMU when none is asked for: what the pair's flanks carry.

    The top is the torque at which the nominal pitch-point contact stress reaches
    :func:`model.capacity.table_contact_stress` (1.5 GPa for steel, the endurance limit of
    case-hardened flanks, ISO 6336-5; 1125 N m for B-1.37), cut below the torque at which the
    extended contact ratio reaches ``MAX_LOADED_PAIRS`` (the model supports up to three loaded
    pairs; B-1.37 gets there at about 2.1 kN m), and widened to include ``covering`` (a sweep
    torque) when given. The bottom is 1 % of the top: below it the first point's coefficients hold,
    which a start from rest needs. ``DEFAULT_RANGE_TORQUES`` points keep the grid spacing at 1 % of
    the top, as fine as the fixed [10, 200] N m table of 20 points was for B-1.37 (a hunting-period
    pair keeps ``DEFAULT_TORQUES``: its tables grow with every point).

    Raises
    ------
    ContactRatioError
        When ``covering`` itself lies at or above the contact-ratio limit.
    """
    from model import MAX_LOADED_PAIRS, ContactRatioError, contact_ratio_torque
    from model.capacity import table_contact_stress, torque_at_contact_stress

    sigma = table_contact_stress(pair)
    hi = round_down(torque_at_contact_stress(pair, sigma))
    reason = f"nominal contact stress {sigma / 1e9:.3g} GPa at the top"
    t = abs(float(covering)) if covering is not None else 0.0
    model = build_model(pair)
    try:
        model.contact_interval(max(hi, t) / model.mesh.pinion.base_radius)
    except ContactRatioError:
        limit = contact_ratio_torque(model, MAX_LOADED_PAIRS)
        if t >= limit:
            raise ContactRatioError(
                f"pair {pair.name!r} at torque {t:g} N.m: above {limit:.4g} N.m the extended contact "
                f"ratio reaches {MAX_LOADED_PAIRS} ({MAX_LOADED_PAIRS + 1} loaded tooth pairs, not modelled); "
                f"choose --torque below {limit:.4g}"
            ) from None
        if limit * (1 - 1e-3) < hi:
            hi = round_down(limit * (1 - 1e-3))
            reason = f"{MAX_LOADED_PAIRS + 1} loaded tooth pairs just above the top"
    lo = round_down(hi / 100.0)
    if t > hi:
        hi, reason = t, "the torque asked for at the top"
    if 0.0 < t < lo:
        lo = t
    hunting = pair.pinion.deviates or pair.gear.deviates
    return DefaultTable((lo, hi), DEFAULT_TORQUES if hunting else DEFAULT_RANGE_TORQUES, reason)


def default_torque_range(pair: GearPair, covering: float | None = None) -> tuple[float, float]:
    """The |T| range [N m] of :func:`default_table`."""
    return default_table(pair, covering).torque_range


def _build_in_subprocess(
    pair: GearPair, output: Path, torque_range, torques: int, compiled_kernel=None, platforms=None
) -> FmuSpec:
    import pickle
    import subprocess

    with tempfile.TemporaryDirectory(prefix="gear_fmu_sub_") as tmp:
        job = Path(tmp) / "job.pkl"
        job.write_bytes(pickle.dumps((pair, str(output), tuple(torque_range), torques, compiled_kernel, platforms)))
        code = (
            "import pickle, sys; from gear_fmu.export.build import build_fmu; "
            "p, o, r, t, k, f = pickle.loads(open(sys.argv[1], 'rb').read()); "
            "s = build_fmu(p, o, r, t, compiled_kernel=k, platforms=f); "
            "open(sys.argv[1], 'wb').write(pickle.dumps(s))"
        )
        subprocess.run([sys.executable, "-c", code, str(job)], check=True, cwd=tmp)
        return pickle.loads(job.read_bytes())


def _tables_digest(tables: dict) -> str:
    plain, knots = json_tables(tables)
    digest = hashlib.sha256(json.dumps(plain, sort_keys=True).encode())
    if knots is not None:
        digest.update(np.ascontiguousarray(knots, dtype="<f8").tobytes())
    return digest.hexdigest()


def build_fmu(
    pair: GearPair | str | Path,
    output: str | Path | None = None,
    torque_range=DEFAULT_TORQUE_RANGE,
    torques: int = DEFAULT_TORQUES,
    runtime: str = "python",
    fmi_version: int = 2,
    source_only: bool = False,
    tables: dict | None = None,
    compiled_kernel: bool | None = None,
    platforms=None,
    ports: str = "torque",
) -> FmuSpec:
    """Build the FMU of a pair; returns where it went and its names.

    Parameters
    ----------
    pair : GearPair, str or path
        The pair, or what :func:`model.load_pair` reads: a built-in pair's name (``"B-1.37"``) or a
        pair file (``"my_pair.toml"``).
    output : path, optional
        The ``.fmu`` to write (default ``GearMesh_<pair>.fmu`` in the working directory).
    torque_range : (float, float)
        |T| range of the stiffness table [N m].
    torques : int
        Points of the torque grid.
    runtime : {"python", "native"}
        The PythonFMU slave (FMI 2.0, the reference) or the C runtime.
    fmi_version : {2, 3}
        FMI version; 3 needs the native runtime.
    source_only : bool
        Native runtime only: the sources without a compiled binary.
    tables : dict, optional
        ``fmu_tables(pair, torque_range, torques)`` when the caller has them already.
    compiled_kernel : bool, optional
        Python runtime only: also compile the integrator kernel to a C library in the FMU's
        resources (``gear_fmu/native/kernel_abi.c``, the native runtime's kernel), which the slave
        calls instead of compiling kernel.py with numba in every process: it starts in about
        0.1 s instead of 1-2 s. None (default): when a C compiler is found; True: required;
        False: never (the slave then uses kernel.py, numba-compiled with an on-disk cache).
    platforms : str or sequence of str, optional
        FMI 3.0 platform tuples to compile for, comma-separated, or ``"all"``
        (``gear_fmu.export.platforms.PLATFORMS``): the native binaries, or the Python runtime's kernel
        library. Default: this machine's platform alone. FMI 2.0 names no aarch64-linux folder, so
        there ``all`` means linux64, win64 and a universal darwin64. A missing cross toolchain is
        an error naming the package to install.
    ports : {"torque", "coupling"}
        The FMU's layout. ``"torque"`` (default): pinion torque and gear speed in, the mesh with the
        mass models of ``mass_model``. ``"coupling"``: both shaft speeds in, both mesh torques out,
        for a mesh between two shaft models that own the inertias
        (:mod:`gear_fmu.export.coupling_export`; FMI 2.0, co-simulation and, native, Model Exchange).
    """
    if isinstance(pair, (str, os.PathLike)):
        from model import load_pair

        pair = load_pair(pair)
    elif not isinstance(pair, GearPair):
        raise TypeError(f"pair must be a GearPair, a built-in pair's name or a pair file (got {type(pair).__name__})")
    if runtime not in RUNTIMES:
        raise ValueError(f"--runtime must be one of {', '.join(RUNTIMES)} (got {runtime!r})")
    if fmi_version not in (2, 3):
        raise ValueError(f"--fmi must be 2 or 3 (got {fmi_version})")
    if runtime == "python" and (fmi_version != 2 or source_only):
        raise ValueError(
            "the python runtime builds FMI 2.0 FMUs with binaries only; "
            "use --runtime native for --fmi 3 or --source-only"
        )
    if ports not in PORTS:
        raise ValueError(f"--ports must be one of {', '.join(PORTS)} (got {ports!r})")
    if ports == "coupling":
        return _coupling_spec(pair, output, torque_range, torques, runtime, fmi_version, source_only, tables, platforms)
    if runtime == "native":
        tables = tables if tables is not None else fmu_tables(pair, torque_range, torques)
        return _native_spec(tables, pair.name, output, fmi_version, source_only, platforms)
    if installed_builder() is None:
        out = Path(output) if output else Path(f"GearMesh_{_slug(pair.name)}.fmu")
        return _build_in_subprocess(pair, out.resolve(), torque_range, torques, compiled_kernel, platforms)

    tables = dict(tables) if tables is not None else fmu_tables(pair, torque_range, torques)
    digest = _tables_digest(tables)
    slug = _slug(pair.name)
    model_name = f"GearMesh_{slug}"
    module_name = f"gearmesh_{slug.lower()}_{digest[:10]}"
    tables["model_name"] = model_name
    tables["guid"] = str(uuid.uuid5(uuid.NAMESPACE_URL, f"gear-fmu:{digest}"))
    output = Path(output) if output else Path(f"{model_name}.fmu")
    libraries, launcher = build_python_fmu(tables, model_name, module_name, output, compiled_kernel, platforms)
    return FmuSpec(
        path=output,
        model_name=model_name,
        module_name=module_name,
        tables=tables,
        kernel_library=bool(libraries),
        platforms=tuple(libraries),
        launcher=launcher,
    )


def _coupling_spec(
    pair: GearPair,
    output,
    torque_range,
    torques: int,
    runtime: str,
    fmi_version: int,
    source_only: bool,
    tables,
    platforms,
) -> FmuSpec:
    """Build the coupling FMU of a pair (``gear_fmu.export.coupling_export``) and describe it."""
    from gear_fmu.export.coupling_export import build_coupling_fmu

    if fmi_version != 2 or source_only:
        raise ValueError("--ports coupling builds FMI 2.0 FMUs with binaries: leave out --fmi 3 and --source-only")
    if pair.pinion.deviates or pair.gear.deviates:
        raise ValueError(
            "--ports coupling holds one mesh cycle's tables: a pair with per-tooth deviations, run-out, spalls or "
            "cracks needs the torque layout (the default), whose tables cover the hunting period"
        )
    tables = dict(tables) if tables is not None else fmu_tables(pair, torque_range, torques)
    name = f"GearCoupling_{_slug(pair.name)}"
    path, launcher = build_coupling_fmu(
        tables, name, Path(output) if output else Path(f"{name}.fmu"), runtime, platforms
    )
    from gear_fmu.export.platforms import parse_platforms

    return FmuSpec(
        path=path,
        model_name=name,
        module_name=name,
        tables=dict(tables, model_name=name),
        runtime=runtime,
        platforms=parse_platforms(platforms, 2) if runtime == "native" else (),
        launcher=launcher,
    )


def _native_spec(tables: dict, pair_name: str, output, fmi_version: int, source_only: bool, platforms) -> FmuSpec:
    """Build the native FMU of ``tables`` (``gear_fmu.export.native_export``) and describe it."""
    from gear_fmu.export.native_export import build_native_fmu
    from gear_fmu.export.platforms import parse_platforms

    model_name = f"GearMesh_{_slug(pair_name)}"
    output = Path(output) if output else Path(f"{model_name}.fmu")
    path, token = build_native_fmu(
        tables, model_name, _tables_digest(tables), output, fmi_version, source_only, platforms
    )
    return FmuSpec(
        path=path,
        model_name=model_name,
        module_name=model_name,
        tables=dict(tables, model_name=model_name, guid=token),
        runtime="native",
        fmi_version=fmi_version,
        platforms=() if source_only else parse_platforms(platforms, fmi_version),
    )
