"""Explorer 1, the worked example of docs/explorer1.md: the file's numbers follow from its stated
sources and assumptions, the energy-sink and linearised time constants agree, and a simulation
grows the nutation at the linearised rate with H and the energy balance closed."""
import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

import polhode
from polhode.stability import energy_sink_time_constant
from polhode.units import rpm

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("explorer1", ROOT / "examples" / "explorer1.py")
explorer1 = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(explorer1)
SPIN = rpm(750)


def test_file_follows_from_the_stated_sources_and_assumptions():
    sc = explorer1.explorer()
    M, length, radius = 13.97, 2.051, 0.076               # JPL / NSSDC
    n_whips, m_w, l_w = 4, 0.03, 0.56                       # assumed
    m_body = M - n_whips * m_w
    I_t = m_body * (3 * radius**2 + length**2) / 12         # solid cylinder
    np.testing.assert_allclose(np.diag(sc.inertia), [I_t, I_t, m_body * radius**2 / 2], rtol=1e-6)
    assert len(sc.devices) == n_whips
    for whip in sc.devices:
        J_c = m_w * l_w**2 / 12
        mu = m_w * m_body / (m_w + m_body)
        assert whip.hinge_inertia == pytest.approx(J_c + mu * (l_w / 2)**2, rel=1e-3)
        # flapping frequency under spin: the centrifugal stiffness of a hinged rod
        k_c = SPIN**2 * (mu * (l_w / 2) * (radius + l_w / 2) + J_c)
        omega_f = math.sqrt(k_c / whip.hinge_inertia)
        assert omega_f / SPIN == pytest.approx(1.097, abs=1e-3)
        assert whip.damping == pytest.approx(2 * 0.003 * whip.hinge_inertia * omega_f, rel=0.01)
        assert np.linalg.norm(whip.hinge) == pytest.approx(radius)
        assert abs(np.dot(whip.axis, whip.hinge)) < 1e-12 and whip.axis[2] == 0.0   # tangential


@pytest.mark.slow
def test_energy_sink_linearisation_and_simulation_agree():
    """At zeta = 3 % (tau ~ 2 min, a short run): the quasi-rigid and the linearised growth
    constants within the method's 10 %, and the simulated passage of the nutation from 1 deg to
    10 deg at tau ln(tan 10 / tan 1) to 3 % (the small-angle growth exp(t / tau) of tan nu)."""
    sc = explorer1.explorer(0.03)
    es = energy_sink_time_constant(sc, 3, SPIN)
    assert es.time_constant < 0 and es.linearized_time_constant < 0      # growth: unstable
    assert abs(es.ratio - 1) < 0.10
    tau = -es.linearized_time_constant
    nu0 = math.radians(explorer1.NUTATION0_DEG)
    traj = polhode.simulate(sc, explorer1.initial_rates(sc, SPIN, nu0), 1.2 * tau * math.log(10),
                            rtol=1e-11, atol=1e-13, sample_dt=1.0)
    nu = traj.nutation(3)
    assert nu[0] == pytest.approx(nu0, rel=1e-9)
    t10 = np.interp(math.radians(10), np.maximum.accumulate(nu), traj.t)
    predicted = tau * math.log(math.tan(math.radians(10)) / math.tan(nu0))
    assert t10 == pytest.approx(predicted, rel=0.03)
    H = np.linalg.norm(traj.angular_momentum(), axis=1)
    assert np.max(np.abs(H - H[0])) < 1e-9 * H[0]
    E, D = traj.energy(), traj.dissipated()
    assert D[-1] > 1e-3 * E[0]                                           # the whips did work
    assert np.max(np.abs(E - E[0] + D)) < 1e-10 * E[0]


@pytest.mark.slow
def test_nominal_flip_within_one_orbit():
    sc = explorer1.explorer()
    run = explorer1.flip(sc, SPIN, 1.0 * explorer1.ORBIT_MIN * 60)
    assert run["times_min"][89] is not None and run["times_min"][89] < explorer1.ORBIT_MIN
    I = np.diag(sc.locked_inertia)
    assert run["final_rate_rev_s"] == pytest.approx(750 / 60 * I[2] / I[0], rel=0.01)
    assert run["energy_balance"] < 1e-7
