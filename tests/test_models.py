"""Momentum exchange, dissipation and environment torques (lecture slides 26-55).

Independent truths: the lecture's explicit equations solved with numpy (not the kernel's
elimination), conservation of inertial H, the energy balance, and the linear theory of slides 32,
46 and 56.
"""
import numpy as np
import pytest

import polhode
from polhode.models.equations import rhs
from polhode.planning import pack
from polhode.units import rpm

I_LEC = np.array([10.0, 30.0, 20.0])


def deriv(sc, y, t=0.0):
    dy = np.empty_like(y)
    rhs(t, y, *pack(sc), dy)
    return dy


def test_one_wheel_per_axis_matches_slide_34():
    # torque-law wheels with constant commanded torques J_i: slide 34 equations, solved directly
    IR = np.array([0.3, 0.5, 0.7])
    Jm = np.array([0.02, -0.05, 0.01])
    M = np.array([0.1, 0.2, -0.3])
    wheels = [polhode.Wheel(np.eye(3)[i], IR[i], law="torque", torque=[[0.0, Jm[i]]])
              for i in range(3)]
    sc = polhode.Spacecraft(I_LEC, wheels=wheels, torques=[polhode.BodyTorque(M)])
    w = np.array([0.3, -0.2, 1.1])
    Om = np.array([10.0, -20.0, 30.0])
    y = np.concatenate([[1, 0, 0, 0], w, Om, [0, 0, 0]])
    dy = deriv(sc, y)
    I1, I2, I3 = I_LEC
    w1, w2, w3 = w
    # unknowns x = [w1', w2', w3', Om1', Om2', Om3']
    A = np.zeros((6, 6))
    b = np.zeros(6)
    A[0, [0, 3]] = I1, IR[0]
    b[0] = M[0] - (I3 - I2) * w2 * w3 - IR[2] * Om[2] * w2 + IR[1] * Om[1] * w3
    A[1, [1, 4]] = I2, IR[1]
    b[1] = M[1] - (I1 - I3) * w1 * w3 - IR[0] * Om[0] * w3 + IR[2] * Om[2] * w1
    A[2, [2, 5]] = I3, IR[2]
    b[2] = M[2] - (I2 - I1) * w2 * w1 - IR[1] * Om[1] * w1 + IR[0] * Om[0] * w2
    for i in range(3):
        A[3 + i, [i, 3 + i]] = IR[i], IR[i]
        b[3 + i] = Jm[i]
    x = np.linalg.solve(A, b)
    assert np.allclose(dy[4:10], x, rtol=1e-13, atol=1e-15)
    # accumulators: external power M.w, motor power sum J_i Om_i
    assert np.isclose(dy[11], M @ w, rtol=1e-14)
    assert np.isclose(dy[10], Jm @ Om, rtol=1e-14)


def test_rotor_on_axis_3_held_at_constant_speed_matches_slide_36():
    sc = polhode.Spacecraft(I_LEC, wheels=[polhode.Wheel([0, 0, 1], 2.0, speed=rpm(400))])
    w = np.array([0.3, -0.2, 1.1])
    wR = rpm(400)
    y = np.concatenate([[1, 0, 0, 0], w, [wR], [0, 0, 0]])
    dy = deriv(sc, y)
    I1, I2, I3 = I_LEC
    IR = 2.0
    w1, w2, w3 = w
    expect = [-((I3 - I2) * w2 * w3 + IR * wR * w2) / I1,
              -((I1 - I3) * w1 * w3 - IR * wR * w1) / I2,
              -((I2 - I1) * w2 * w1) / I3]
    assert np.allclose(dy[4:7], expect, rtol=1e-14)
    assert dy[7] == 0.0               # exact: a held speed's derivative is the literal 0


def test_fuel_ball_matches_rahn_barba_equations_of_slide_30():
    J, D = 1.5, 0.7
    sc = polhode.Spacecraft(I_LEC, damper=polhode.FuelBall(J, D))
    w = np.array([0.3, -0.2, 1.1])
    sg = np.array([0.05, 0.1, -0.2])
    y = np.concatenate([[1, 0, 0, 0], w, sg, [0, 0, 0]])
    dy = deriv(sc, y)
    I1, I2, I3 = I_LEC
    wd = np.array([(D * sg[0] - (I3 - I2) * w[1] * w[2]) / (I1 - J),
                   (D * sg[1] - (I1 - I3) * w[0] * w[2]) / (I2 - J),
                   (D * sg[2] - (I2 - I1) * w[1] * w[0]) / (I3 - J)])
    sd = -D * sg / J - wd - np.cross(w, sg)
    assert np.allclose(dy[4:7], wd, rtol=1e-14)
    assert np.allclose(dy[7:10], sd, rtol=1e-13)
    assert np.isclose(dy[12], D * sg @ sg, rtol=1e-14)


def _devices():
    return dict(
        wheels=[polhode.Wheel([1, 0, 0], 0.5, speed=50.0, law="free"),
                polhode.Wheel([0, 0.6, 0.8], 0.4, speed=-30.0, law="viscous", friction=0.01),
                polhode.Wheel([0, 0, 1], 0.3, speed=20.0, law="constant_speed"),
                polhode.Wheel([0.6, 0, 0.8], 0.2, law="torque",
                              torque=[[0, 0.05], [5, -0.05], [10, 0.0]])],
        cmgs=[polhode.CMG([0, 0, 1], [1, 0, 0], momentum=5.0, rate=0.05),
              polhode.CMG([1, 0, 0], [0, 1, 0], momentum=3.0, rate=[[0, 0.1], [8, -0.1]])],
        damper=polhode.FuelBall(1.0, 0.3, rate=[0.01, 0.02, 0.0]))


@pytest.mark.parametrize("device", ["wheels", "cmgs", "damper", "all"])
def test_torque_free_composition_conserves_H_and_closes_energy_balance(device):
    kw = _devices() if device == "all" else {device: _devices()[device]}
    sc = polhode.Spacecraft(I_LEC, **kw)
    tr = polhode.simulate(sc, [0.2, -0.3, 0.5], 20.0, rtol=1e-12, atol=1e-14, sample_dt=0.5)
    H = tr.angular_momentum("inertial")
    assert np.max(np.linalg.norm(H - H[0], axis=1)) / np.linalg.norm(H[0]) < 1e-10
    T = tr.energy()
    balance = T - T[0] - tr.motor_work() - tr.external_work() + tr.dissipated()
    assert np.max(np.abs(balance)) / T[0] < 1e-10
    assert np.all(np.diff(tr.dissipated()) >= 0)


def test_free_wheels_conserve_energy_and_dampers_only_remove_it():
    free = polhode.Spacecraft(I_LEC, wheels=[polhode.Wheel([0, 0, 1], 0.5, 40.0, law="free"),
                                             polhode.Wheel([1, 1, 1] / np.sqrt(3), 0.2, 10.0,
                                                           law="free")])
    tr = polhode.simulate(free, [0.2, 0.4, 0.5], 50.0, rtol=1e-12, atol=1e-14)
    T = tr.energy()
    assert np.max(np.abs(T / T[0] - 1)) < 1e-11
    # free wheels keep their absolute axial rate e.(w) + Omega (torque-free bearing)
    e = np.array([0, 0, 1.0])
    assert np.allclose(tr.omega @ e + tr.wheel_speed[:, 0], 0.5 + 40.0, rtol=1e-11)
    damped = polhode.Spacecraft(I_LEC, damper=polhode.FuelBall(2.0, 2.0))
    tr = polhode.simulate(damped, [rpm(60), rpm(0.5), rpm(0.5)], 300.0, rtol=1e-11, atol=1e-14)
    T = tr.energy()
    assert np.all(np.diff(T) <= 1e-12 * T[0])
    assert np.allclose(T[0] - T, tr.dissipated(), rtol=0, atol=1e-9 * T[0])


def test_major_axis_rule_with_fuel_ball():
    # slides 27-31: a spin started near the minor axis (axis 1 of diag(10, 30, 20)) ends about the
    # major axis (axis 2), |H| unchanged; the rigid body without the damper stays near axis 1.
    w0 = [rpm(60), rpm(0.5), rpm(0.5)]
    damped = polhode.Spacecraft(I_LEC, damper=polhode.FuelBall(2.0, 2.0))
    tr = polhode.simulate(damped, w0, 2000.0, rtol=1e-10, sample_dt=10.0)
    Hb = tr.angular_momentum("body")
    Hn = np.linalg.norm(Hb, axis=1)
    assert abs(Hn[-1] / Hn[0] - 1) < 1e-8
    assert abs(Hb[-1, 1]) / Hn[-1] > 1 - 1e-9          # all momentum about the major axis
    T_min = Hn[0] ** 2 / (2 * I_LEC[1])                  # slide 29: minimum energy at fixed H
    assert np.isclose(tr.energy()[-1], T_min, rtol=1e-6)
    rigid = polhode.simulate(I_LEC, w0, 2000.0, rtol=1e-10, sample_dt=10.0)
    assert np.all(np.abs(rigid.omega[:, 0]) > 0.99 * rpm(60))


def _nutation(tr, axis=2):
    Hb = tr.angular_momentum("body")
    s = np.sign(Hb[0, axis])
    return np.degrees(np.arccos(np.clip(s * Hb[:, axis] / np.linalg.norm(Hb, axis=1), -1, 1)))


@pytest.mark.parametrize("w_R_rpm, damped, kept", [
    (400, False, True), (200, False, False),            # rigid: stable iff |w_R| > 300 rpm
    (-700, True, True), (-450, True, False),           # dissipation: stable iff > 300 or < -600
    (-450, False, True),                               # ... where the rigid model says stable
])
def test_lecture_dual_spin_examples(w_R_rpm, damped, kept):
    # slides 37-38: I = diag(10, 30, 20) kg m^2, n = 60 rpm about axis 3, I_R = 2 kg m^2
    damper = polhode.FuelBall(2.0, 2.0) if damped else None
    sc = polhode.Spacecraft(I_LEC, wheels=[polhode.Wheel([0, 0, 1], 2.0, speed=rpm(w_R_rpm))],
                            damper=damper)
    tr = polhode.simulate(sc, [rpm(1), rpm(1), rpm(60)], 600.0, rtol=1e-9, sample_dt=1.0)
    nut = _nutation(tr)
    if kept:
        assert nut.max() < 15.0
    else:
        assert nut.max() > 45.0


@pytest.mark.parametrize("w_R_rpm", [400.0, -400.0, 1000.0])
def test_dual_spin_small_perturbation_frequency_matches_slide_32(w_R_rpm):
    I1, I2, I3 = I_LEC
    n, IR, wR = rpm(60), 2.0, rpm(w_R_rpm)
    k2 = (n * (I3 - I2) + IR * wR) * (n * (I3 - I1) + IR * wR) / (I1 * I2)
    assert k2 > 0
    sc = polhode.Spacecraft(I_LEC, wheels=[polhode.Wheel([0, 0, 1], IR, speed=wR)])
    period = 2 * np.pi / np.sqrt(k2)
    tr = polhode.simulate(sc, [1e-6, 0, n], 20 * period, rtol=1e-12, atol=1e-16,
                          sample_dt=period / 200)
    w1 = tr.omega[:, 0]
    crossings = np.nonzero(np.diff(np.sign(w1)) > 0)[0]
    tc = tr.t[crossings] - w1[crossings] * (tr.t[1] - tr.t[0]) / (w1[crossings + 1] - w1[crossings])
    measured = np.mean(np.diff(tc))
    assert np.isclose(measured, period, rtol=1e-6)


def test_inertial_torque_changes_H_linearly():
    M_N = np.array([0.01, -0.02, 0.03])
    sc = polhode.Spacecraft([3.0, 4.0, 5.0], torques=[polhode.InertialTorque(M_N)])
    tr = polhode.simulate(sc, [0.5, -0.3, 0.8], 30.0, rtol=1e-12, atol=1e-14)
    H = tr.angular_momentum("inertial")
    assert np.allclose(H, H[0] + np.outer(tr.t, M_N), rtol=0, atol=1e-10)
    assert np.allclose(tr.external_work()[-1], tr.energy()[-1] - tr.energy()[0], rtol=1e-9)


def test_body_torque_about_symmetry_axis_spins_up_linearly():
    sc = polhode.Spacecraft([5.0, 5.0, 8.0], torques=[polhode.BodyTorque([0, 0, 0.4])])
    tr = polhode.simulate(sc, [0.1, 0.0, 1.0], 10.0, method="rk4", dt=1e-3)
    assert np.allclose(tr.omega[:, 2], 1.0 + 0.4 * tr.t / 8.0, rtol=1e-12)


def test_constant_torque_epicycloid_of_slide_46():
    # axisymmetric spinner, small transverse torque M1: theta1, theta2 of the 1-2-3 sequence
    I, I3, n, M1 = 10.0, 15.0, 5.0, 1e-3
    lam = (I - I3) * n / I
    mu = M1 / I
    Ap, wp = mu / (lam * (n - lam)), n - lam
    An, wn = mu / (lam * n), n
    sc = polhode.Spacecraft([I, I, I3], torques=[polhode.BodyTorque([M1, 0, 0])])
    tr = polhode.simulate(sc, [0, 0, n], 20.0, rtol=1e-12, atol=1e-15, sample_dt=0.01)
    th = tr.euler("123")
    t = tr.t
    th1 = -Ap * (1 - np.cos(wp * t)) + An * (1 - np.cos(wn * t))
    th2 = Ap * np.sin(wp * t) - An * np.sin(wn * t)
    amp = abs(Ap) + abs(An)
    assert np.max(np.abs(th[:, 0] - th1)) < 1e-3 * amp
    assert np.max(np.abs(th[:, 1] - th2)) < 1e-3 * amp


ORBIT = polhode.CircularOrbit(radius=7.0e6)
N_ORB = ORBIT.mean_motion


def test_gravity_gradient_equilibrium_stays():
    # slide 55: aligned with the orbit frame, w = [0, -n, 0]
    sc = polhode.Spacecraft([300.0, 400.0, 200.0], torques=[polhode.GravityGradient(ORBIT)])
    tr = polhode.simulate(sc, [0, -N_ORB, 0], 5 * ORBIT.period, rtol=1e-12, atol=1e-16,
                          sample_dt=60.0)
    ang = tr.euler("321", relative_to="orbit")
    assert np.max(np.abs(ang)) < 1e-9
    assert np.allclose(tr.omega, [0, -N_ORB, 0], atol=1e-14)


def test_gravity_gradient_torque_formula_of_slide_54():
    # M^B = 3 n^2 [-c1 c2^2 s1 (I2-I3), c1 c2 s2 (I3-I1), s1 c2 s2 (I1-I2)] at t = 0 (A = N)
    Iv = np.array([300.0, 400.0, 200.0])
    sc = polhode.Spacecraft(Iv, torques=[polhode.GravityGradient(ORBIT)])
    from polhode.attitude import euler_to_quat
    th3, th2, th1 = 0.3, -0.2, 0.4       # sequence 321 relative to A
    q = euler_to_quat([th3, th2, th1], "321")
    y = np.concatenate([q, [0, 0, 0], [0, 0, 0]])
    dy = deriv(sc, y)
    c1, s1, c2, s2 = np.cos(th1), np.sin(th1), np.cos(th2), np.sin(th2)
    I1, I2, I3 = Iv
    M = 3 * N_ORB**2 * np.array([-c1 * c2**2 * s1 * (I2 - I3), c1 * c2 * s2 * (I3 - I1),
                                 s1 * c2 * s2 * (I1 - I2)])
    assert np.allclose(dy[4:7] * Iv, M, rtol=1e-12, atol=0)


def test_pitch_libration_frequency():
    I1, I2, I3 = 300.0, 400.0, 200.0
    sc = polhode.Spacecraft([I1, I2, I3], torques=[polhode.GravityGradient(ORBIT)])
    from polhode.attitude import euler_to_quat
    q0 = euler_to_quat([0.0, 1e-4, 0.0], "321")     # pitch theta2 offset
    w_lib = N_ORB * np.sqrt(3 * (I1 - I3) / I2)
    period = 2 * np.pi / w_lib
    tr = polhode.simulate(sc, [0, -N_ORB, 0], 10 * period, q0=q0, rtol=1e-12, atol=1e-16,
                          sample_dt=period / 400)
    th2 = tr.euler("321", relative_to="orbit")[:, 1]
    crossings = np.nonzero(np.diff(np.sign(th2)) > 0)[0]
    dt = tr.t[1] - tr.t[0]
    tc = tr.t[crossings] - th2[crossings] * dt / (th2[crossings + 1] - th2[crossings])
    assert np.isclose(np.mean(np.diff(tc)), period, rtol=1e-5)


@pytest.mark.parametrize("inertia, bounded", [
    ([300.0, 400.0, 200.0], True),      # k1 = 0.67 > k3 = 0.5 > 0: Lagrange region
    ([400.0, 300.0, 200.0], False),     # k1 = 0.25, k3 = -0.5: unstable
])
def test_gravity_gradient_lagrange_region_bounded_outside_departs(inertia, bounded):
    sc = polhode.Spacecraft(inertia, torques=[polhode.GravityGradient(ORBIT)])
    from polhode.attitude import euler_to_quat
    q0 = euler_to_quat(np.radians([1.0, 1.0, 1.0]), "321")
    tr = polhode.simulate(sc, [0, -N_ORB, 0], 20 * ORBIT.period, q0=q0, rtol=1e-10,
                          sample_dt=ORBIT.period / 50)
    ang = np.degrees(np.abs(tr.euler("321", relative_to="orbit")))
    if bounded:
        assert ang.max() < 5.0
    else:
        assert ang.max() > 30.0


def _ramp(t):
    return 0.01 * min(t, 5.0) - 0.002 * t


@pytest.mark.slow
def test_commanded_torque_callable_runs_compiled_and_matches_table():
    import numba

    ts = np.linspace(0, 10, 2001)
    table = np.column_stack([ts, [_ramp(t) for t in ts]])
    njitted = numba.njit(_ramp)
    cf = numba.cfunc("float64(float64)")(_ramp)
    results = []
    for torque in (table, _ramp, njitted, cf):
        sc = polhode.Spacecraft(I_LEC, wheels=[polhode.Wheel([0, 0, 1], 0.5, law="torque",
                                                             torque=torque)])
        tr = polhode.simulate(sc, [0.1, 0.0, 0.5], 10.0, rtol=1e-12, atol=1e-14, sample_dt=1.0)
        T = tr.energy()
        assert np.allclose(T - T[0], tr.motor_work(), rtol=0, atol=1e-10 * T[0])
        results.append(tr.omega[-1])
    # the table interpolates the piecewise-linear ramp exactly (its kink lies on a row)
    for r in results[1:]:
        assert np.allclose(r, results[0], rtol=1e-9, atol=1e-12)


def test_commanded_torque_callable_that_numba_cannot_compile():
    def needs_python(t):
        return float(str(t)[:3]) * {"a": 1}["a"]

    with pytest.raises(ValueError, match="wheel.torque: numba cannot compile .*needs_python"):
        polhode.Wheel([0, 0, 1], 0.5, law="torque", torque=needs_python)
    import numba
    wrong = numba.cfunc("float64(float64, float64)")(lambda t, x: t)
    with pytest.raises(ValueError, match="signature"):
        polhode.Wheel([0, 0, 1], 0.5, law="torque", torque=wrong)
