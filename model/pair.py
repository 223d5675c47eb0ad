"""Gear-pair parameter sets: frozen dataclasses, TOML files, validation.

A gear-pair file is human-editable TOML. Lengths are in metres, the pressure angle in degrees (the
only non-SI field, because that is how every drawing states it; it is converted to radians on
loading), stresses in pascals and density in kg/m^3. The built-in pairs of Zheng et al. (2022),
Table E.1, live in ``model/pairs/*.toml``.

Every field is validated on loading; a bad value raises :class:`PairError` whose message names the
field and the allowed range. Unknown keys are rejected, so a typo never silently falls back to a
default.
"""

from __future__ import annotations

import copy
import math
import re
import tomllib
import warnings
from dataclasses import dataclass, replace
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

__all__ = [
    "GearBody",
    "GearPair",
    "PairError",
    "PlausibilityWarning",
    "builtin_pairs",
    "load_pair",
    "pair_from_dict",
    "parse_overrides",
]


class PlausibilityWarning(UserWarning):
    """A value within its allowed range that looks like a unit slip (MPa for Pa, mm for m)."""


class PairError(ValueError):
    """A gear-pair definition is invalid; the message names the field and the allowed range."""


@dataclass(frozen=True)
class GearBody:
    """One gear body of a spur pair.

    Attributes
    ----------
    teeth : int
        Number of teeth z.
    addendum : float
        Addendum coefficient ha* (tip radius Ra = Rp + ha* m). A value below 1 turns the tip down
        without moving the root circle.
    bore_radius : float
        Inner bore radius R_int [m], where the fillet-foundation ring is held fixed.
    fillet_half_angle : float or None
        Half tooth angle at the root circle theta_f [rad]. ``None`` derives it from the generating
        rack (see :func:`model.geometry.fillet_half_angle`).
    """

    teeth: int
    addendum: float = 1.0
    bore_radius: float = 0.01
    fillet_half_angle: float | None = None


@dataclass(frozen=True)
class GearPair:
    """A spur gear pair on the standard centre distance; the pinion drives.

    All quantities in SI units (angles in radians).
    """

    name: str
    module: float
    pinion: GearBody
    gear: GearBody
    pressure_angle: float = math.radians(20.0)
    face_width: float = 0.02
    youngs_modulus: float = 206.8e9
    poisson_ratio: float = 0.3
    density: float = 7850.0
    tip_clearance: float = 0.25
    rack_tip_radius: float = 0.38
    half_backlash: float = 1.0e-5
    damping_ratio: float = 0.04
    plane: str = "auto"
    description: str = ""

    def with_changes(self, **changes: Any) -> "GearPair":
        """Return a validated copy with some fields replaced."""
        new = replace(self, **changes)
        validate_pair(new)
        return new


_TOP_KEYS = {
    "name": str,
    "description": str,
    "module": float,
    "pressure_angle": float,
    "face_width": float,
    "youngs_modulus": float,
    "poisson_ratio": float,
    "density": float,
    "tip_clearance": float,
    "rack_tip_radius": float,
    "half_backlash": float,
    "damping_ratio": float,
    "plane": str,
}
_BODY_KEYS = {"teeth": int, "addendum": float, "bore_radius": float, "fillet_half_angle": float}
_BODY_NAMES = ("pinion", "gear")


def _pairs_dir():
    return resources.files("model").joinpath("pairs")


def builtin_pairs() -> dict[str, str]:
    """Names and one-line descriptions of the built-in gear pairs."""
    out = {}
    for entry in sorted(_pairs_dir().iterdir(), key=lambda p: p.name):
        if entry.name.endswith(".toml"):
            data = tomllib.loads(entry.read_text(encoding="utf-8"))
            out[entry.name[:-5]] = data.get("description", "")
    return out


def _coerce(path: str, value: Any, kind: type) -> Any:
    if kind is str:
        if not isinstance(value, str):
            raise PairError(f"{path} must be a string (got {value!r})")
        return value
    if kind is int:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or float(value) != int(value):
            raise PairError(f"{path} must be a whole number (got {value!r})")
        return int(value)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise PairError(f"{path} must be a number (got {value!r})")
    value = float(value)
    if not math.isfinite(value):
        raise PairError(f"{path} must be finite (got {value!r})")
    return value


def pair_from_dict(data: Mapping[str, Any], source: str = "<dict>") -> GearPair:
    """Build and validate a :class:`GearPair` from a parsed TOML mapping (pressure angle in degrees)."""
    unknown = set(data) - set(_TOP_KEYS) - set(_BODY_NAMES)
    if unknown:
        raise PairError(
            f"{source}: unknown key(s) {sorted(unknown)}; allowed: {sorted(set(_TOP_KEYS) | set(_BODY_NAMES))}"
        )
    top = {}
    for key, kind in _TOP_KEYS.items():
        if key in data:
            top[key] = _coerce(key, data[key], kind)
    if "module" not in top:
        raise PairError(f"{source}: missing required key 'module' (m, in metres)")
    bodies = {}
    for body in _BODY_NAMES:
        raw = data.get(body)
        if not isinstance(raw, Mapping):
            raise PairError(f"{source}: missing table [{body}] with at least 'teeth'")
        unknown = set(raw) - set(_BODY_KEYS)
        if unknown:
            raise PairError(f"{source}: unknown key(s) {sorted(unknown)} in [{body}]; allowed: {sorted(_BODY_KEYS)}")
        if "teeth" not in raw:
            raise PairError(f"{source}: missing key {body}.teeth")
        kwargs = {k: _coerce(f"{body}.{k}", raw[k], kind) for k, kind in _BODY_KEYS.items() if k in raw}
        bodies[body] = GearBody(**kwargs)
    if "pressure_angle" in top:
        deg = top.pop("pressure_angle")
        if not 5.0 <= deg <= 40.0:
            raise PairError(f"pressure_angle must be in [5, 40] degrees (got {deg})")
        top["pressure_angle"] = math.radians(deg)
    top.setdefault("name", Path(source).stem if source != "<dict>" else "custom")
    pair = GearPair(pinion=bodies["pinion"], gear=bodies["gear"], **top)
    validate_pair(pair)
    return pair


def _warn_implausible(pair: GearPair) -> None:
    """Warn about values that pass the range checks but look like a unit slip (SI units are expected)."""
    if pair.youngs_modulus < 1e9:
        warnings.warn(PlausibilityWarning(f"youngs_modulus = {pair.youngs_modulus:g} Pa is below 1e9 Pa: in MPa or GPa? "
                                          "(SI units: steel is about 2.06e11 Pa)"), stacklevel=3)
    if pair.face_width > 1.0:
        warnings.warn(PlausibilityWarning(f"face_width = {pair.face_width:g} m is above 1 m: in mm? (SI units: metres)"),
                      stacklevel=3)
    if pair.module > 0.1:
        warnings.warn(PlausibilityWarning(f"module = {pair.module:g} m is above 0.1 m: in mm? (SI units: metres)"),
                      stacklevel=3)


_PLAIN_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._+-]{0,79}")


def _positive(name: str, value: float) -> None:
    if not value > 0.0:
        raise PairError(f"{name} must be > 0 (got {value})")


def validate_pair(pair: GearPair) -> None:
    """Check that a pair is a buildable, conjugate spur pair; raise :class:`PairError` if not.

    Checks: positive sizes; 0 < nu < 0.5; h = Rf/R_int > 1; no pointed tip; no undercut by the
    generating rack; the mating tip stays above the base circle (no involute interference); and an
    involute contact ratio of at least 1.
    """
    # Imported here to keep the dataclasses free of the geometry module at import time.
    from . import geometry

    _warn_implausible(pair)
    if not _PLAIN_NAME.fullmatch(pair.name):
        raise PairError(f"name must be a plain file name of letters, digits and . _ + - (got {pair.name!r}); "
                        "it names the pair's FMU and cache files")
    _positive("module", pair.module)
    _positive("face_width", pair.face_width)
    _positive("youngs_modulus", pair.youngs_modulus)
    _positive("density", pair.density)
    if not 0.0 < pair.poisson_ratio < 0.5:
        raise PairError(f"poisson_ratio must be in (0, 0.5) (got {pair.poisson_ratio})")
    if not 0.0 <= pair.tip_clearance <= 0.6:
        raise PairError(f"tip_clearance c* must be in [0, 0.6] (got {pair.tip_clearance})")
    if not 0.0 <= pair.rack_tip_radius <= 0.6:
        raise PairError(f"rack_tip_radius rho* must be in [0, 0.6] (got {pair.rack_tip_radius})")
    if pair.half_backlash < 0.0:
        raise PairError(f"half_backlash b must be >= 0 m (got {pair.half_backlash})")
    if pair.half_backlash > 0.1 * pair.module:
        raise PairError(f"half_backlash b must be <= 0.1 module = {0.1 * pair.module:g} m (got {pair.half_backlash})")
    if not 0.0 <= pair.damping_ratio < 1.0:
        raise PairError(f"damping_ratio zeta must be in [0, 1) (got {pair.damping_ratio})")
    if pair.plane not in ("auto", "strain", "stress"):
        raise PairError(f"plane must be 'auto', 'strain' or 'stress' (got {pair.plane!r})")
    for label, body in (("pinion", pair.pinion), ("gear", pair.gear)):
        if body.teeth < 6 or body.teeth > 1000:
            raise PairError(f"{label}.teeth must be in [6, 1000] (got {body.teeth})")
        if not 0.3 <= body.addendum <= 1.5:
            raise PairError(f"{label}.addendum ha* must be in [0.3, 1.5] (got {body.addendum})")
        _positive(f"{label}.bore_radius", body.bore_radius)
        g = geometry.body_geometry(pair, body)
        h = g.root_radius / body.bore_radius
        if not h > 1.0:
            raise PairError(
                f"{label}.bore_radius must be smaller than the root radius Rf = {g.root_radius:g} m "
                f"(h = Rf/R_int must be > 1, got {h:.4g})"
            )
        if h > 50.0:
            raise PairError(f"{label}.bore_radius too small: h = Rf/R_int must be <= 50 (got {h:.4g})")
        if g.tip_half_angle <= 0.0:
            raise PairError(
                f"{label}: pointed tooth, the tip thickness is {2 * g.tip_half_angle * g.tip_radius:.3g} m; "
                f"reduce {label}.addendum (now {body.addendum}) or increase teeth"
            )
        limit = geometry.undercut_limit(pair)
        if g.pitch_radius * math.sin(pair.pressure_angle) ** 2 < limit - 1e-12:
            zmin = 2 * limit / (pair.module * math.sin(pair.pressure_angle) ** 2)
            raise PairError(
                f"{label}.teeth = {body.teeth} is undercut by the generating rack; "
                f"need at least {math.ceil(zmin - 1e-9)} teeth at this pressure angle"
            )
        if body.fillet_half_angle is not None and not 0.0 < body.fillet_half_angle < math.pi / body.teeth:
            raise PairError(
                f"{label}.fillet_half_angle must be in (0, pi/z = {math.pi / body.teeth:.4g}) rad "
                f"(got {body.fillet_half_angle})"
            )
    mesh = geometry.mesh_geometry(pair)
    if mesh.start_roll_pinion <= 0.0 or mesh.start_roll_gear_end <= 0.0:
        raise PairError(
            "the mating tip reaches below a base circle (involute interference); "
            "reduce the addenda or increase the tooth numbers"
        )
    if mesh.contact_ratio < 1.0:
        raise PairError(
            f"involute contact ratio must be >= 1 for continuous drive (got {mesh.contact_ratio:.4f}); "
            "increase the addenda or the tooth numbers"
        )


def _set_dotted(data: dict, key: str, value: Any) -> None:
    parts = key.split(".")
    if len(parts) == 1:
        if key in _BODY_KEYS:
            # A body key without a body applies to both bodies.
            for body in _BODY_NAMES:
                data.setdefault(body, {})[key] = value
            return
        if key not in _TOP_KEYS:
            raise PairError(f"--set: unknown key {key!r}; allowed: {sorted(set(_TOP_KEYS) | set(_BODY_KEYS))}")
        data[key] = value
        return
    if len(parts) != 2 or parts[0] not in _BODY_NAMES or parts[1] not in _BODY_KEYS:
        raise PairError(f"--set: unknown key {key!r}; use pinion.<key> or gear.<key> with <key> in {sorted(_BODY_KEYS)}")
    data.setdefault(parts[0], {})[parts[1]] = value


def parse_overrides(items: list[str] | None) -> dict[str, Any]:
    """Parse ``key=value`` strings (TOML values) into a mapping; dotted keys address one body."""
    out: dict[str, Any] = {}
    for item in items or []:
        if "=" not in item:
            raise PairError(f"--set expects key=value (got {item!r})")
        key, text = (s.strip() for s in item.split("=", 1))
        try:
            value = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            value = text  # a bare string such as plane=stress
        out[key] = value
    return out


def load_pair(name_or_path: str | Path, overrides: Mapping[str, Any] | None = None) -> GearPair:
    """Load a built-in pair by name (``"B-1.37"``) or a TOML file by path, then apply overrides.

    Parameters
    ----------
    name_or_path : str or Path
        A built-in name (see :func:`builtin_pairs`) or the path of a ``.toml`` file.
    overrides : mapping, optional
        ``{"bore_radius": 0.03, "pinion.addendum": 0.9, ...}``; a body key without a body applies to
        both bodies. Values use the file's units (pressure angle in degrees).
    """
    text_name = str(name_or_path)
    path = Path(text_name)
    # Only a plain name can be a built-in; anything with a separator is a path.
    builtin = _pairs_dir().joinpath(f"{text_name}.toml") if _PLAIN_NAME.fullmatch(text_name) else None
    if path.suffix == ".toml" or path.exists() or builtin is None:
        if not path.is_file():
            raise PairError(f"gear-pair file not found: {path}")
        text, source = path.read_text(encoding="utf-8"), str(path)
    elif builtin is not None and builtin.is_file():
        text, source = builtin.read_text(encoding="utf-8"), text_name
    else:
        raise PairError(
            f"unknown gear pair {text_name!r}: not a built-in ({', '.join(builtin_pairs())}) and no such file"
        )
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise PairError(f"{source}: not valid TOML: {exc}") from None
    data = copy.deepcopy(data)
    for key, value in (overrides or {}).items():
        _set_dotted(data, key, value)
    return pair_from_dict(data, source=source)
