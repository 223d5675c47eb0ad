"""The torques at which the extended contact ratio reaches a value: where a third tooth pair comes in
(Zheng et al. 2022, Section 6.1, Fig. 6.3), and where the model's limit of loaded pairs is reached.
"""

from __future__ import annotations

import math

import numpy as np

from .loadshare import ContactRatioError, PairModel
from .roots import illinois

__all__ = ["contact_ratio_torque", "triple_contact_torque"]


def contact_ratio_torque(model: PairModel, ratio: float, upper: float = 1e5, rtol: float = 1e-6) -> float:
    """Lowest pinion torque [N m] at which the extended contact ratio reaches ``ratio``.

    The ECR grows monotonically with the load (Section 6.1, Fig. 6.3), so the torque is bracketed
    and the bracket closed to a relative width ``rtol`` by :func:`model.roots.illinois` on ECR(T) - ratio
    (about half the evaluations of bisection); a torque at which the model refuses the contact
    (:class:`ContactRatioError`) counts as above, with no value to interpolate (inf: the steps
    are bisections while an end is such a torque). Without ETC the ECR does not depend on the
    load: the result is 0 if the involute ratio already reaches ``ratio`` and inf otherwise.
    Returns ``inf`` when the torque lies above ``upper``; else the end of the final bracket at
    which ``ratio`` is reached.
    """
    rbp = model.mesh.pinion.base_radius

    def excess(torque: float) -> float:
        try:
            a_in, a_out = model.contact_interval(torque / rbp)
        except ContactRatioError:
            return math.inf
        return (a_out - a_in) / model.pitch - ratio

    f_lo = excess(0.0)
    if f_lo >= 0.0:
        return 0.0
    if not model.options.etc:
        return math.inf
    f_hi = excess(upper)
    if f_hi < 0.0:
        return math.inf
    b, a, f_b = illinois(
        lambda t, index: np.array([excess(float(t[0]))]),
        [0.0],
        [upper],
        [f_lo],
        [f_hi],
        xtol=0.0,
        ftol=0.0,
        rtol=rtol,
        iterations=200,
    )
    return float(b[0] if f_b[0] >= 0.0 else a[0])


def triple_contact_torque(model: PairModel, upper: float = 1e5, rtol: float = 1e-6) -> float:
    """Lowest pinion torque T3 [N m] at which a third tooth pair comes into contact (ECR = 2)."""
    return contact_ratio_torque(model, 2.0, upper, rtol)
