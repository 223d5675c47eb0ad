"""Spur-gear mesh stiffness with load-dependent extended tooth contact.

The analytical model of Zheng, Hu, He, Xiao and Zhang, "On the extended tooth contact and nonlinear
dynamics for spur gears - An analytical model", Mechanism and Machine Theory 175 (2022) 104958.

Quick use::

    from model import load_pair, mesh_stiffness
    result = mesh_stiffness(load_pair("B-1.37"), torque=170.0)
    result.extended_contact_ratio, result.mean_stiffness, result.natural_frequency

SI units throughout (N, m, N.m, rad, Hz).
"""

from .contact_ratio import contact_ratio_torque, triple_contact_torque
from .geometry import MeshGeometry, mesh_geometry
from .loadshare import (
    MAX_LOADED_PAIRS,
    ContactRatioError,
    ModelOptions,
    PairModel,
    build_model,
)
from .mesh import MeshStiffness, StiffnessTable, mesh_stiffness, stiffness_table
from .pair import GearBody, GearPair, PairError
from .pairfile import builtin_pairs, load_pair

__all__ = [
    "GearBody",
    "GearPair",
    "MeshGeometry",
    "MeshStiffness",
    "ModelOptions",
    "PairError",
    "PairModel",
    "StiffnessTable",
    "ContactRatioError",
    "MAX_LOADED_PAIRS",
    "contact_ratio_torque",
    "triple_contact_torque",
    "build_model",
    "builtin_pairs",
    "load_pair",
    "mesh_geometry",
    "mesh_stiffness",
    "stiffness_table",
]
