"""Rigid-body simulation: conservation laws, agreement of integrators, convergence, scipy parity."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

import polhode
from polhode.simulation import IntegrationError

I_LECTURE = np.array([10.0, 30.0, 20.0])   # slide 37, Example I


def euler_rhs(I):
    """Euler's equations in principal axes + quaternion kinematics, written independently."""
    def f(t, y):
        q, w = y[:4], y[4:]
        qw = np.array([-q[1:] @ w, *(q[0] * w + np.cross(q[1:], w))])
        return np.concatenate([0.5 * qw, -np.cross(w, I * w) / I])
    return f


def invariants(traj):
    return traj.energy(), traj.angular_momentum("inertial")


@pytest.mark.parametrize("omega0", [[0.1, 0.01, 6.283], [2.0, -1.0, 0.5], [0.3, 5.0, 0.2]])
def test_dop853_conserves_energy_and_inertial_momentum_over_1000s(omega0):
    traj = polhode.simulate(I_LECTURE, omega0, 1000.0, rtol=1e-12, atol=1e-14, sample_dt=5.0)
    T, H = invariants(traj)
    assert np.max(np.abs(T / T[0] - 1)) < 1e-10
    assert np.max(np.linalg.norm(H - H[0], axis=1)) / np.linalg.norm(H[0]) < 1e-10


def test_splitting_keeps_H_to_roundoff_and_energy_bounded():
    w0 = [0.4, 0.05, 3.0]
    traj = polhode.simulate(I_LECTURE, w0, 2000.0, method="splitting", dt=0.01, sample_dt=1.0)
    T, H = invariants(traj)
    Hn = np.linalg.norm(H, axis=1)
    # |H| is projected back each step (an ulp); the output's rotation to B and H_N = C_NB I w
    # round ~10 eps of |H| more: 5e-14 = 225 eps
    assert np.max(np.abs(Hn / Hn[0] - 1)) < 5e-14
    assert np.max(np.linalg.norm(H - H[0], axis=1)) / Hn[0] < 1e-12
    assert np.max(np.abs(np.linalg.norm(traj.q, axis=1) - 1)) < 1e-14   # q / |q|: 3.5 eps
    err = np.abs(T / T[0] - 1)
    assert err.max() < 1e-7
    # no secular drift: the error in the last tenth is not larger than in the first tenth
    n = len(err) // 10
    assert err[-n:].max() < 3 * err[:n].max() + 1e-15


def test_three_integrators_agree():
    w0 = [0.3, 0.2, 2.0]
    kw = dict(sample_dt=0.5)
    a = polhode.simulate(I_LECTURE, w0, 50.0, rtol=1e-12, atol=1e-14, **kw)
    b = polhode.simulate(I_LECTURE, w0, 50.0, method="rk4", dt=1e-3, **kw)
    c = polhode.simulate(I_LECTURE, w0, 50.0, method="splitting", dt=1e-3, **kw)
    for other in (b, c):
        assert np.allclose(other.t, a.t)
        assert np.max(np.abs(other.omega - a.omega)) < 1e-8
        R = other.rotation().inv() * a.rotation()
        assert np.max(R.magnitude()) < 1e-8


@pytest.mark.parametrize("axis, flips", [(0, False), (1, False), (2, True)])
def test_major_minor_axis_spin_stays_intermediate_flips(axis, flips):
    # I = [10, 30, 20]: axis 1 minor, axis 2 major, axis 3 intermediate (slide 26)
    w0 = np.full(3, 1e-3)
    w0[axis] = 2.0
    traj = polhode.simulate(I_LECTURE, w0, 200.0, sample_dt=0.1)
    spin = traj.omega[:, axis]
    assert (spin.min() < -1.0) == flips
    if not flips:
        assert np.all(spin > 1.99)


def test_matches_scipy_dop853_step_for_step():
    w0 = np.array([0.3, 2.0, 0.5])   # near the major axis: no amplification of round-off
    y0 = np.concatenate([[1, 0, 0, 0], w0])
    t = np.linspace(0, 20, 41)
    ref = solve_ivp(euler_rhs(I_LECTURE), (0, 20), y0, method="DOP853", rtol=1e-10, atol=1e-12,
                    t_eval=t)
    traj = polhode.simulate(I_LECTURE, w0, 20.0, rtol=1e-10, atol=1e-12, sample_dt=0.5)
    # same algorithm, same steps: identical up to round-off accumulated by operation order
    # right-hand-side evaluations (stages of accepted and rejected steps + dense output) agree to
    # within one step's worth
    assert abs(traj.info["rhs_evaluations"] - ref.nfev) <= 12
    assert np.max(np.abs(ref.y.T[:, 4:] - traj.omega)) < 1e-11
    assert np.max(np.abs(ref.y.T[:, :4] - traj.q)) < 1e-11


def test_full_tensor_inertia_equals_rotated_principal_problem():
    r_BP = Rotation.from_euler("ZXZ", [0.4, -1.1, 2.3])        # P axes -> B axes
    C_BP = r_BP.as_matrix()
    I_B = C_BP @ np.diag(I_LECTURE) @ C_BP.T
    w_P = np.array([0.5, 0.1, 1.5])
    for method, kw in (("dop853", dict(rtol=1e-12, atol=1e-14)), ("rk4", dict(dt=1e-3)),
                       ("splitting", dict(dt=1e-3))):
        p = polhode.simulate(I_LECTURE, w_P, 20.0, method=method, sample_dt=1.0, **kw)
        b = polhode.simulate(I_B, C_BP @ w_P, 20.0, q0=r_BP.inv().as_quat(scalar_first=True),
                             method=method, sample_dt=1.0, **kw)
        assert np.max(np.abs(b.omega @ C_BP - p.omega)) < 1e-9
        # q_NB * C_BP = q_NP
        R = (b.rotation() * r_BP).inv() * p.rotation()
        assert np.max(R.magnitude()) < 1e-9


@pytest.mark.parametrize("method, order", [("rk4", 4), ("splitting", 4)])
def test_fixed_step_methods_converge_at_their_order(method, order):
    w0 = [0.3, 0.2, 2.0]
    ref = polhode.simulate(I_LECTURE, w0, 10.0, rtol=1e-13, atol=1e-15, sample_dt=10.0)
    errs = []
    for dt in (0.02, 0.01):
        tr = polhode.simulate(I_LECTURE, w0, 10.0, method=method, dt=dt, sample_dt=10.0)
        errs.append(np.max(np.abs(tr.omega[-1] - ref.omega[-1])))
    rate = np.log2(errs[0] / errs[1])
    assert abs(rate - order) < 0.3


def test_output_is_sampled_not_every_step():
    tr = polhode.simulate(I_LECTURE, [0.1, 0.2, 1.0], 100.0, method="rk4", dt=1e-4,
                          sample_dt=10.0)
    assert tr.info["steps"] == 10**6
    assert len(tr) == 11
    assert np.allclose(tr.t, np.arange(11) * 10.0)


def test_uneven_final_step_and_sample_grid():
    tr = polhode.simulate(I_LECTURE, [0.1, 0.2, 1.0], 1.05, method="rk4", dt=0.1, sample_dt=0.5)
    assert np.allclose(tr.t, [0, 0.5, 1.0, 1.05])
    ref = polhode.simulate(I_LECTURE, [0.1, 0.2, 1.0], 1.05, sample_dt=0.5, rtol=1e-12)
    assert np.allclose(tr.t, ref.t) and np.max(np.abs(tr.omega - ref.omega)) < 1e-5


def test_zero_rate_stays_at_rest():
    for method in ("dop853", "rk4", "splitting"):
        tr = polhode.simulate(I_LECTURE, [0, 0, 0], 10.0, method=method, dt=0.1, sample_dt=1.0)
        assert np.all(tr.omega == 0) and np.allclose(tr.q, [1, 0, 0, 0])


def test_trajectory_exports_roundtrip(tmp_path):
    tr = polhode.simulate(I_LECTURE, [0.1, 0.2, 1.0], 5.0, sample_dt=1.0)
    tr.to_csv(tmp_path / "t.csv")
    data = np.loadtxt(tmp_path / "t.csv", delimiter=",", skiprows=1)
    assert data.shape == (6, len(tr.columns()))
    assert np.array_equal(data[:, 5:8], tr.omega)          # copies through files: no arithmetic
    tr.to_npz(tmp_path / "t.npz")
    back = polhode.Trajectory.load_npz(tmp_path / "t.npz", tr.spacecraft)
    assert np.array_equal(back.q, tr.q) and back.info["method"] == "dop853"
    tr.to_netcdf(tmp_path / "t.nc")
    from scipy.io import netcdf_file
    with netcdf_file(tmp_path / "t.nc", "r", mmap=False) as f:
        assert np.array_equal(f.variables["omega3_rad_s"][:], tr.omega[:, 2])
        assert np.array_equal(f.variables["time"][:], tr.t)


@pytest.mark.parametrize("kwargs, match", [
    (dict(t_final=0.0), "t_final"),
    (dict(t_final=-1.0), "t_final"),
    (dict(omega0=[0, 0, np.nan]), "omega0"),
    (dict(omega0=[0, 0]), "omega0"),
    (dict(q0=[1, 0, 0]), "q0"),
    (dict(q0=[2, 0, 0, 0]), "q0"),
    (dict(method="euler"), "method"),
    (dict(method="rk4", dt=0.0), "dt"),
    (dict(method="rk4", dt=-1.0), "dt"),
    (dict(rtol=0.0), "rtol"),
    (dict(rtol=2.0), "rtol"),
    (dict(atol=-1.0), "atol"),
    (dict(sample_dt=0.0), "sample_dt"),
    (dict(method="rk4", dt=0.3, sample_dt=1.0), "multiple"),
    (dict(max_steps=0), "max_steps"),
])
def test_bad_input_names_the_parameter(kwargs, match):
    args = dict(omega0=[0.1, 0.2, 1.0], t_final=10.0)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        polhode.simulate(I_LECTURE, **args)


def test_slightly_off_quaternion_is_normalised():
    tr = polhode.simulate(I_LECTURE, [0, 0, 1.0], 1.0, q0=[1.0 + 1e-6, 0, 0, 0])
    # exact: one nonzero component, sqrt(x * x) = x and x / x = 1 in IEEE arithmetic
    assert abs(np.linalg.norm(tr.q[0]) - 1) < 1e-15


def test_max_steps_raises_integration_error():
    with pytest.raises(IntegrationError, match="max_steps"):
        polhode.simulate(I_LECTURE, [0.1, 0.2, 1.0], 100.0, max_steps=5)


def test_written_files_get_the_usual_permissions(tmp_path):
    import os
    tr = polhode.simulate(I_LECTURE, [0.1, 0.2, 1.0], 1.0, sample_dt=0.5)
    tr.to_npz(tmp_path / "t.npz")
    umask = os.umask(0)
    os.umask(umask)
    assert (os.stat(tmp_path / "t.npz").st_mode & 0o777) == (0o666 & ~umask)
