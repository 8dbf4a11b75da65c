"""M, C, K assembled from elements, checked against closed forms and the printed rows."""
import numpy as np
import pytest

from afv_dynamics.model import build_model, load_preset
from afv_dynamics.model.assembly import HEAD, SEAT, WHEEL0, assemble
from afv_dynamics.model.modal import undamped_modes
from afv_dynamics.model.params import SpringDamper


@pytest.fixture(params=['paper', 'plausible'])
def params(request):
    return load_preset(request.param).with_seat(x=0.9)   # off the c.g. to exercise Xp terms


def test_matrices_symmetric_and_mass_positive_definite(params):
    mech = assemble(params)
    for name in ('mass', 'damping', 'stiffness'):
        mat = getattr(mech, name)
        np.testing.assert_array_equal(mat, mat.T, err_msg=name)
    assert np.all(np.linalg.eigvalsh(mech.mass) > 0)
    assert np.all(np.linalg.eigvalsh(mech.stiffness) > 0)   # grounded through the track pads


def test_static_deflection_under_a_head_load_matches_series_springs(params):
    """A force F down on the head, by hand: springs in series and in parallel."""
    force = -100.0
    o, v = params.occupant, params.vehicle
    q = np.linalg.solve(assemble(params).stiffness, np.eye(14)[HEAD] * force)
    # Occupant: head-neck, then Ktth in parallel with (Kut series Klt), then the cushion.
    torso = o.upper_torso_thigh.stiffness + 1 / (1 / o.upper_lower_torso.stiffness
                                                 + 1 / o.lower_torso_thigh.stiffness)
    chain = 1 / o.head_neck.stiffness + 1 / torso + 1 / o.thigh_seat.stiffness \
        + 1 / v.seat.stiffness
    # Chassis on seven suspension units, each in series with its track pad.
    k = np.array([1 / (1 / s.stiffness + 1 / t.stiffness) for s, t in zip(v.suspension, v.track,
                                                                      strict=True)])
    x = np.array(v.wheel_positions)
    bounce, pitch = np.linalg.solve([[k.sum(), (k * x).sum()], [(k * x).sum(), (k * x * x).sum()]],
                                    [force, force * v.seat_x])
    floor = bounce + v.seat_x * pitch
    np.testing.assert_allclose(q[HEAD], floor + force * chain, rtol=1e-10)
    np.testing.assert_allclose(q[5], bounce, rtol=1e-10)
    np.testing.assert_allclose(q[6], pitch, rtol=1e-10)
    wheel_deflection = (force * 0 + (k * (bounce + x * pitch))) / np.array(
        [t.stiffness for t in v.track])
    np.testing.assert_allclose(q[WHEEL0:], wheel_deflection, rtol=1e-9)


def test_occupant_lumped_on_seat_matches_two_dof_closed_form():
    """Rigid occupant (one mass on the cushion) over the seat on Kp, chassis held still."""
    p = load_preset('plausible')
    rigid = SpringDamper(1e13, 1.0)
    o = p.occupant
    import dataclasses
    p = dataclasses.replace(p, occupant=dataclasses.replace(
        o, head_neck=rigid, upper_lower_torso=rigid, upper_torso_thigh=rigid,
        lower_torso_thigh=rigid))
    p = dataclasses.replace(p, vehicle=dataclasses.replace(
        p.vehicle, chassis_mass=1e12, pitch_inertia=1e12))
    m_occ, m_seat = o.total_mass, p.vehicle.seat_mass
    k_cushion, k_seat = o.thigh_seat.stiffness, p.vehicle.seat.stiffness
    # det([[Kp + Kth - mp w^2, -Kth], [-Kth, Kth - mo w^2]]) = 0, a quadratic in w^2.
    a = m_seat * m_occ
    b = -(m_occ * (k_seat + k_cushion) + m_seat * k_cushion)
    c = k_seat * k_cushion
    w2 = np.sort(np.roots([a, b, c]).real)
    expected_hz = np.sqrt(w2) / (2 * np.pi)
    modes = undamped_modes(build_model(p))
    seat_modes = sorted(m.frequency_hz for m in modes if m.dominant_dof in (
        'thigh_pelvis', 'seat', 'upper_torso', 'head', 'lower_torso') and m.frequency_hz < 1e3)
    np.testing.assert_allclose(seat_modes[:2], expected_hz, rtol=1e-5)


def test_rows_of_the_printed_system_matrix_that_are_right():
    """Rows A2, A8, A16, A24 of eq 16 as printed (ERRATA 7 lists the wrong ones)."""
    p = load_preset('paper')
    A = build_model(p).A
    o, v = p.occupant, p.vehicle
    mh, mth, mw = o.head_mass, o.thigh_pelvis_mass, v.wheel_masses[0]
    kh, ch = o.head_neck.stiffness, o.head_neck.damping
    row2 = np.zeros(28)
    row2[:4] = [-kh / mh, -ch / mh, kh / mh, ch / mh]
    np.testing.assert_allclose(A[1], row2, rtol=1e-12)
    kth, cth, ktth, ctth = (o.thigh_seat.stiffness, o.thigh_seat.damping,
                            o.upper_torso_thigh.stiffness, o.upper_torso_thigh.damping)
    klt, clt = o.lower_torso_thigh.stiffness, o.lower_torso_thigh.damping
    row8 = np.zeros(28)
    row8[2:10] = [ktth / mth, ctth / mth, klt / mth, clt / mth, (-kth - ktth - klt) / mth,
                  (-cth - ctth - clt) / mth, kth / mth, cth / mth]
    np.testing.assert_allclose(A[7], row8, rtol=1e-12)
    k1, c1, kw, cw = (v.suspension[0].stiffness, v.suspension[0].damping, v.track[0].stiffness,
                      v.track[0].damping)
    row16 = np.zeros(28)
    row16[10:16] = [k1 / mw, c1 / mw, k1 * 2.5 / mw, c1 * 2.5 / mw, (-k1 - kw) / mw,
                    (-c1 - cw) / mw]
    np.testing.assert_allclose(A[15], row16, rtol=1e-12)
    row24 = np.zeros(28)   # wheel 5, behind the c.g.: -K5 l5 / mw5
    row24[10:14] = [k1 / mw, c1 / mw, -k1 * 0.8 / mw, -c1 * 0.8 / mw]
    row24[22:24] = [(-k1 - kw) / mw, (-c1 - cw) / mw]
    np.testing.assert_allclose(A[23], row24, rtol=1e-12)


def test_printed_input_matrix_is_the_paper_option():
    p = load_preset('paper')
    paper_b = build_model(p, input_mode='paper').B
    expected = np.zeros((28, 14))
    for i in range(7):   # B_i = Kw_i / mw_i in row 16 + 2i (1-based), eq 16
        expected[15 + 2 * i, i] = p.vehicle.track[i].stiffness / p.vehicle.wheel_masses[i]
    np.testing.assert_array_equal(paper_b, expected)
    full_b = build_model(p).B
    np.testing.assert_array_equal(full_b[:, :7], expected[:, :7])
    for i in range(7):   # ERRATA 2: Cw_i da_i/dt drives the same row
        assert full_b[15 + 2 * i, 7 + i] == pytest.approx(
            p.vehicle.track[i].damping / p.vehicle.wheel_masses[i])


def test_seat_attachment_is_consistent_off_the_cg():
    """ERRATA 6: the seat spring pulls the chassis at Y + Xp theta in all three equations."""
    p = load_preset('plausible').with_seat(x=1.5)
    k = assemble(p).stiffness
    kp = p.vehicle.seat.stiffness
    # Moving only the seat by 1 m: reaction on bounce -Kp, on pitch -Kp Xp.
    np.testing.assert_allclose(k[[5, 6], SEAT], [-kp, -kp * 1.5])
