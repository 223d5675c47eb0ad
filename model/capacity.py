r"""The nominal contact stress of a pair: a load's plausibility, in the numbers a gear designer uses.

At the pitch point C the flanks are cylinders of radii rho_i = r_b,i tan(alpha_w) (the roll
lengths there), loaded by the normal force F_n = T / r_b1 over the face width b. Hertz's line
contact gives the peak pressure

    sigma_H = sqrt(F_n E' / (2 pi b rho_red)),  1/rho_red = 1/rho_1 + 1/rho_2,  E' = E / (1 - nu^2)

for two bodies of one material (Johnson, Contact Mechanics, 1985, Eq. 4.45 with
E* = E' / 2). This is ISO 6336-2's nominal contact stress sigma_H0 = Z_H Z_E sqrt(F_t (u + 1) /
(d_1 b u)) without the contact-ratio factor (Z_epsilon = 1, the load on one pair), which is the
same formula written with F_t = F_n cos(alpha_w) and the zone factor Z_H.

A case-hardened steel's endurance limit is sigma_H,lim ~ 1.5 GPa (ISO 6336-5, MQ); the FZG type C
pair at its pitting test's top load stage 12 (534.5 N m) gives 2.2 GPa by this formula.
``CONTACT_STRESS_LIMIT`` is above both: a load beyond it is a unit slip or a torque no steel flank
carries.
"""

from __future__ import annotations

import math
import warnings

from .geometry import MeshGeometry, mesh_geometry
from .pair import GearPair, GeometryWarning

__all__ = [
    "pitch_contact_stress",
    "torque_at_contact_stress",
    "table_contact_stress",
    "warn_implausible_load",
    "CONTACT_STRESS_LIMIT",
    "ENDURANCE_CONTACT_STRESS",
]

# [Pa]: above this nominal contact stress a load is reported (module docstring).
CONTACT_STRESS_LIMIT = 3.0e9
# [Pa]: the contact endurance limit sigma_H,lim of case-hardened steel (ISO 6336-5, MQ), the load
# capacity a default stiffness table reaches (gear_fmu.export.build.default_torque_range).
ENDURANCE_CONTACT_STRESS = 1.5e9
# [Pa]: E' = E / (1 - nu^2) of the softest steel (E = 200 GPa, nu = 0.3): the modulus from which
# on ENDURANCE_CONTACT_STRESS holds unscaled (table_contact_stress).
STEEL_PLANE_MODULUS = 200e9 / (1.0 - 0.3**2)


def pitch_contact_stress(pair: GearPair, torque: float, mesh: MeshGeometry | None = None) -> float:
    """sigma_H [Pa]: the Hertzian peak pressure at the pitch point under pinion torque ``torque`` [N m],
    the whole load on one tooth pair (module docstring); ``mesh`` is the pair's geometry, where the
    caller has it already."""
    mesh = mesh_geometry(pair) if mesh is None else mesh
    rho_1 = mesh.pinion.base_radius * math.tan(mesh.pressure_angle)
    rho_2 = mesh.gear.base_radius * math.tan(mesh.pressure_angle)
    rho_red = rho_1 * rho_2 / (rho_1 + rho_2)
    force = abs(torque) / mesh.pinion.base_radius
    e_plane = pair.youngs_modulus / (1.0 - pair.poisson_ratio**2)
    return math.sqrt(force * e_plane / (2.0 * math.pi * pair.face_width * rho_red))


def torque_at_contact_stress(pair: GearPair, sigma: float, mesh: MeshGeometry | None = None) -> float:
    """T [N m]: the pinion torque whose nominal pitch-point contact stress is ``sigma`` [Pa], the
    inverse of :func:`pitch_contact_stress`: sigma goes as sqrt(T) (sigma^2 = F_n E' / (2 pi b
    rho_red), F_n = T / r_b1), so T = (sigma / sigma(1 N m))^2 N m."""
    return (sigma / pitch_contact_stress(pair, 1.0, mesh)) ** 2


def table_contact_stress(pair: GearPair) -> float:
    """The nominal contact stress [Pa] a pair's default stiffness table reaches: steel's endurance
    limit ``ENDURANCE_CONTACT_STRESS`` (1.5 GPa) for E' of steel and above, and for a softer
    material scaled with its plane modulus E', so the contact strain sigma_H / E' stays steel's at
    its limit (0.68 %: 23 MPa for acetal, E = 3 GPa, whose allowable contact stress is some
    40 MPa)."""
    e_plane = pair.youngs_modulus / (1.0 - pair.poisson_ratio**2)
    return ENDURANCE_CONTACT_STRESS * min(1.0, e_plane / STEEL_PLANE_MODULUS)


def warn_implausible_load(
    pair: GearPair, torque: float, mesh: MeshGeometry | None = None, stacklevel: int = 2
) -> float:
    """Warn (:class:`model.pair.GeometryWarning`) when ``torque`` [N m] gives a nominal contact stress
    above ``CONTACT_STRESS_LIMIT``; returns sigma_H [Pa]."""
    sigma = pitch_contact_stress(pair, torque, mesh)
    if sigma > CONTACT_STRESS_LIMIT:
        warnings.warn(
            GeometryWarning(
                f"pair {pair.name!r} at {abs(torque):g} N.m: the nominal contact stress at the pitch point is "
                f"{sigma / 1e9:.3g} GPa, above {CONTACT_STRESS_LIMIT / 1e9:g} GPa that no steel flank carries "
                f"(case-hardened steel: about 1.5 GPa); check the torque and youngs_modulus"
            ),
            stacklevel=stacklevel + 1,
        )
    return sigma
