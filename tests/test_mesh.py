"""Load sharing, extended contact and the mesh-stiffness waveform against the paper and limits."""

import math

import numpy as np
import pytest

from model import ContactRatioError, ModelOptions, build_model, load_pair, mesh_stiffness, stiffness_table
from model.mesh import fourier_content
from model.stiffness import constant_hertz_stiffness, hertz_deflection


def test_ecr_of_pair_b137_at_170_matches_paper(model_b137):
    """Section 5.2: ECR = 1.58 at 170 N.m for B, ICR 1.37, R_int 22.5 mm, with ETC."""
    res = mesh_stiffness(model_b137, 170.0)
    assert res.extended_contact_ratio == pytest.approx(1.58, abs=0.03)
    assert res.involute_contact_ratio == pytest.approx(1.37, abs=0.005)


def test_without_etc_the_theoretical_intervals_hold(model_b137_no_etc):
    res = mesh_stiffness(model_b137_no_etc, 170.0)
    b1, b2, b3, b4 = res.beta
    assert res.contact_bounds == (b2, b3)
    assert res.extended_contact_ratio == pytest.approx(res.involute_contact_ratio, abs=1e-12)
    a = res.mesh_position
    assert res.tooth_offset == (0, 1)
    rho1, rho2 = res.load_share
    assert np.all(rho2[a < b2] == 0.0) and np.all(rho1[a > b3] == 0.0)
    double = (a > b2) & (a < b3)
    assert np.all((rho1[double] > 0.2) & (rho2[double] > 0.2))
    assert np.allclose(rho1 + rho2, 1.0)


def test_load_shares_satisfy_compatibility(model_b137):
    """Where both pairs carry load, their loaded approaches (deflection + gap) are equal (Eq. 2.20)."""
    load = 170.0 / model_b137.mesh.pinion.base_radius
    alpha = np.linspace(model_b137.mesh.beta1, model_b137.mesh.beta4, 41)
    sol = model_b137.share(alpha, load, offsets=(0, 1))
    f1, f2 = sol.force[:, 0], sol.force[:, 1]
    both = (f1 > 0) & (f2 > 0)
    assert both.sum() > 10
    loaded = sol.deflection + sol.gap
    assert np.allclose(loaded[both, 0], loaded[both, 1], rtol=1e-10)
    assert np.allclose(loaded[both, 0], sol.approach[both], rtol=1e-12)
    # an unloaded pair is not pressed into contact: its deflection by the coupling plus its gap
    # stays at or above the approach
    for j in (0, 1):
        free = sol.force[:, j] == 0
        assert np.all(loaded[free, j] >= sol.approach[free] * (1 - 1e-12))
    assert np.allclose(f1 + f2, load)


def test_ecr_tends_to_icr_at_zero_torque_and_grows_with_torque(model_b137):
    torques = [1e-6, 1e-3, 10.0, 50.0, 100.0, 170.0, 200.0]
    ecr = np.array([mesh_stiffness(model_b137, t, points=40).extended_contact_ratio for t in torques])
    icr = model_b137.mesh.contact_ratio
    assert ecr[0] - icr < 0.01
    assert np.all(np.diff(ecr) > 0)
    # nonlinear: the gap grows as the square of the distance, so ECR - ICR grows like sqrt(T)
    ext = ecr - icr
    assert ext[-1] / ext[-4] < 200.0 / 50.0


def test_zero_torque_is_the_documented_limit(model_b137):
    res = mesh_stiffness(model_b137, 0.0)
    assert res.extended_contact_ratio == pytest.approx(res.involute_contact_ratio)
    assert np.all(np.isfinite(res.mesh_stiffness)) and np.all(res.mesh_stiffness == 0.0)
    b1, b2, b3, b4 = res.beta
    double = (res.mesh_position > b2) & (res.mesh_position < b3)
    assert np.allclose(res.share_of(0)[double], 0.5)


def test_tiny_torque_is_finite(model_b137):
    res = mesh_stiffness(model_b137, 1e-9)
    assert np.all(np.isfinite(res.mesh_stiffness)) and np.all(res.mesh_stiffness > 0)


def test_constant_hertz_is_linear_in_torque():
    model = build_model(load_pair("B-1.75"), ModelOptions(hertz="constant", etc=False))
    k1 = mesh_stiffness(model, 50.0).mesh_stiffness
    k2 = mesh_stiffness(model, 200.0).mesh_stiffness
    k0 = mesh_stiffness(model, 0.0).mesh_stiffness
    assert np.allclose(k1, k2, rtol=1e-9) and np.allclose(k0, k1, rtol=1e-9)


def test_hertz_law_values():
    """delta_h = 1.275 F^0.9 / (E^0.9 L^0.8) (Eq. 2.5) and K_h = pi E L / (4 (1 - nu^2)), worked out by hand:

    with logarithms to six digits, 2000^0.9 = 10^2.970927 = 935.13, (206.8e9)^0.9 = 10^10.183996 =
    1.52756e10, 0.02^0.8 = 10^-1.359176 = 0.0437337, so delta_h = 1.275 x 935.13 / (1.52756e10 x
    0.0437337) = 1192.29 / 6.68058e8 = 1.7847e-6 m; pi x 206.8e9 x 0.02 / (4 x 0.91) = 3.5697e9 N/m.
    The hand rounding is below 3e-4; an exponent of 0.8 instead of 0.9 would change delta_h 2-fold.
    """
    e, length, nu = 206.8e9, 0.02, 0.3
    assert hertz_deflection(2000.0, e, length) == pytest.approx(1.7847e-6, rel=3e-4)
    assert constant_hertz_stiffness(e, nu, length) == pytest.approx(3.5697e9, rel=2e-4)
    # the exponents: doubling the force multiplies delta by 2^0.9, doubling the width by 2^-0.8
    assert hertz_deflection(4000.0, e, length) / hertz_deflection(2000.0, e, length) == pytest.approx(2**0.9, rel=1e-12)
    assert hertz_deflection(2000.0, e, 2 * length) / hertz_deflection(2000.0, e, length) == pytest.approx(2**-0.8, rel=1e-12)


def test_stiffness_rises_with_bore_radius():
    k0 = [mesh_stiffness(load_pair("B-1.75", {"bore_radius": r}), 100.0, points=40).mean_stiffness for r in (0.01, 0.03, 0.05)]
    assert k0[0] < k0[1] < k0[2]


def test_natural_frequencies_against_paper():
    """Fig. 5.6: f_n = 2740 Hz (ICR 1.37) and 2900 Hz (ICR 1.77) at 170 N.m; ours are 2908 Hz and 3034 Hz.

    Ours lie 6.1 % and 4.6 % above (README): the paper gives neither its inertia model nor its fillet,
    and we do not tune them, so 8 % is the honest bound. The ratio of the two f_n hardly depends on
    those choices (both pairs share the bodies but for the addendum): paper 1.058, ours 1.043,
    within 2 %.
    """
    fn = {name: mesh_stiffness(load_pair(name), 170.0).natural_frequency for name in ("B-1.37", "B-1.77")}
    assert fn["B-1.37"] == pytest.approx(2740.0, rel=0.08) and fn["B-1.77"] == pytest.approx(2900.0, rel=0.08)
    assert fn["B-1.77"] / fn["B-1.37"] == pytest.approx(2900.0 / 2740.0, rel=0.02)


def test_etc_raises_k0_and_reshapes_harmonics(model_b137, model_b137_no_etc):
    on = mesh_stiffness(model_b137, 170.0)
    off = mesh_stiffness(model_b137_no_etc, 170.0)
    assert on.mean_stiffness > off.mean_stiffness
    rel_k0 = on.mean_stiffness / off.mean_stiffness - 1
    rel_kn = np.abs(on.harmonic_amplitude / off.harmonic_amplitude - 1)
    assert rel_kn.max() > 5 * rel_k0  # "ETC changes K0 and, much more, the Kn"


def test_fourier_content_recovers_a_trig_polynomial():
    x = 2 * math.pi * np.arange(1, 101) / 100
    k = 3e8 + 4e7 * np.cos(x - 0.3) + 1e7 * np.cos(3 * x + 1.1)
    k0, amp, phase = fourier_content(k, 4)
    assert k0 == pytest.approx(3e8)
    assert amp == pytest.approx([4e7, 0, 1e7, 0], abs=1e-3)
    assert phase[0] == pytest.approx(0.3) and phase[2] == pytest.approx(-1.1)


def test_waveform_converges_with_points(model_b137):
    coarse = mesh_stiffness(model_b137, 170.0, points=100)
    fine = mesh_stiffness(model_b137, 170.0, points=800)
    assert coarse.mean_stiffness == pytest.approx(fine.mean_stiffness, rel=2e-3)
    assert coarse.harmonic_amplitude[0] == pytest.approx(fine.harmonic_amplitude[0], rel=1e-2)


def test_transmission_error_definition_agrees_in_double_contact(model_b137):
    other = build_model(model_b137.pair, ModelOptions(stiffness_definition="transmission_error"))
    a = mesh_stiffness(model_b137, 170.0)
    b = mesh_stiffness(other, 170.0)
    b1, b2, b3, b4 = a.beta
    double = (a.mesh_position > b2) & (a.mesh_position < b3)
    single = (a.mesh_position < a.contact_bounds[0]) | (a.mesh_position > a.contact_bounds[1])
    # single contact: both are F / delta; double contact: sum of F_j/delta_j vs W / delta (equal deflections)
    assert np.allclose(a.mesh_stiffness[single | double], b.mesh_stiffness[single | double], rtol=1e-9)
    etc = ~(single | double)
    assert np.all(a.mesh_stiffness[etc] >= b.mesh_stiffness[etc] * (1 - 1e-12))


def test_four_loaded_pairs_are_a_clear_error():
    """Triple contact is modelled; an ECR of 3 (four pairs sharing the load) is refused by name."""
    model = build_model(load_pair("B-1.77"))
    assert mesh_stiffness(model, 600.0, points=40).max_pairs_in_contact == 3
    with pytest.raises(ContactRatioError, match="extended contact ratio reaches 3"):
        mesh_stiffness(model, 20000.0)


def test_sainsot_foundation_option(model_b137):
    """Sainsot's polynomial has no adjacent-tooth coupling: close in single contact, stiffer in double."""
    opts = ModelOptions(foundation="sainsot", etc=False, plane="strain")
    sainsot = mesh_stiffness(build_model(model_b137.pair, opts), 170.0)
    series = mesh_stiffness(build_model(model_b137.pair, ModelOptions(etc=False, plane="strain")), 170.0)
    b1, b2, b3, b4 = series.beta
    a = series.mesh_position
    single = (a < b2) | (a > b3)
    assert np.allclose(sainsot.mesh_stiffness[single], series.mesh_stiffness[single], rtol=0.08)
    assert np.all(sainsot.mesh_stiffness[~single] > series.mesh_stiffness[~single])


def test_stiffness_table_follows_single_results(model_b137):
    table = stiffness_table(model_b137, [50.0, 100.0, 170.0], points=60)
    single = mesh_stiffness(model_b137, 100.0, points=60)
    assert table.mean_stiffness[1] == pytest.approx(single.mean_stiffness, rel=1e-12)
    assert np.all(np.diff(table.extended_contact_ratio) > 0)
    with pytest.raises(ValueError, match="strictly increasing"):
        stiffness_table(model_b137, [100.0, 50.0])


@pytest.mark.parametrize("torque", [-1.0, float("nan"), float("inf")])
def test_bad_torque_rejected(model_b137, torque):
    with pytest.raises(ValueError, match="torque"):
        mesh_stiffness(model_b137, torque)


def test_bad_points_and_harmonics(model_b137):
    with pytest.raises(ValueError, match="points"):
        mesh_stiffness(model_b137, 10.0, points=4)
    with pytest.raises(ValueError, match="harmonics"):
        mesh_stiffness(model_b137, 10.0, points=20, harmonics=10)


def test_sainsot_option_warns_outside_its_fit():
    from model.foundation import SainsotRangeWarning

    with pytest.warns(SainsotRangeWarning, match="plane strain"):
        build_model(load_pair("B-1.37"), ModelOptions(foundation="sainsot"))  # plane stress pair
    with pytest.warns(SainsotRangeWarning, match="h = 1.188"):
        build_model(load_pair("B-1.75", {"bore_radius": 0.06, "plane": "strain"}), ModelOptions(foundation="sainsot"))


@pytest.mark.parametrize(
    "overrides",
    [{"pinion.teeth": 25, "pinion.bore_radius": 0.012},
     {"pinion.teeth": 23, "gear.teeth": 71, "pinion.addendum": 1.1, "gear.addendum": 0.9, "pinion.bore_radius": 0.01, "gear.bore_radius": 0.05}],
)
def test_unequal_pairs(overrides):
    """Different tooth counts, addenda and bores: consistent load sharing and contact ratios."""
    model = build_model(load_pair("B-1.75", overrides))
    res = mesh_stiffness(model, 60.0)
    assert res.involute_contact_ratio < res.extended_contact_ratio < 2.0
    assert np.allclose(sum(res.load_share), 1.0)
    assert np.all(res.mesh_stiffness > 0)
    load = 60.0 / model.mesh.pinion.base_radius
    sol = model.share(res.mesh_position, load)
    loaded = sol.force > 0
    assert np.allclose((sol.deflection + sol.gap)[loaded], np.broadcast_to(sol.approach[:, None], loaded.shape)[loaded], rtol=1e-10)
    # the foundation coupling (adjacent and second neighbours) stays reciprocal with unequal bodies
    c = model.compliance_matrix(res.mesh_position, (-1, 0, 1, 2))
    assert np.allclose(c, np.swapaxes(c, -1, -2), rtol=1e-10, atol=1e-10 * np.abs(c).max())
    assert np.all(np.abs(c[:, 0, 3]) == 0.0)  # three pitches apart: beyond the coupling range


def test_mesh_stiffness_takes_numpy_scalars_but_not_bool(model_b137):
    plain = mesh_stiffness(model_b137, 170.0, points=20).mean_stiffness
    assert mesh_stiffness(model_b137, np.float32(170.0), points=20).mean_stiffness == pytest.approx(plain, rel=1e-12)
    assert mesh_stiffness(model_b137, np.int64(170), points=20).mean_stiffness == pytest.approx(plain, rel=1e-12)
    for bad in (True, np.bool_(True), "170"):
        with pytest.raises(ValueError, match="torque must be a finite number"):
            mesh_stiffness(model_b137, bad, points=20)
