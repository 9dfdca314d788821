"""The viscous ring damper (:mod:`polhode.models.ring_damper`) and the fuel ball given as a
device of the model interface (:mod:`polhode.models.fuel_ball`).

Independent checks: a ring damper is a free wheel with viscous friction (the built-in wheel,
written separately: :mod:`polhode.models.wheel`); the fuel ball through the interface is the
built-in fuel ball, and two equal tanks are one tank of twice the inertia and viscosity; inertial
H conserved and the energy balance closed; the major-axis rule (slides 27-29).
"""
from __future__ import annotations

import numpy as np
import pytest

import polhode
from polhode import batch

HUB = [0.1, 0.1, 0.02]                    # the repository's minor-axis spinner (examples/)
W0 = [0.4, 0.0, 78.5]
TIGHT = dict(rtol=1e-12, atol=1e-14)


def test_ring_damper_is_a_free_wheel_with_viscous_friction():
    axis, J, c = (1.0, 0.0, 0.0), 0.004, 0.0002
    ring = polhode.Spacecraft(HUB, devices=[polhode.RingDamper(axis, J, c, rate0=0.3)])
    wheel = polhode.Spacecraft(HUB, wheels=[polhode.Wheel(axis, J, 0.3, law="viscous",
                                                          friction=c)])
    a = polhode.simulate(ring, W0, 30.0, sample_dt=0.5, **TIGHT)
    b = polhode.simulate(wheel, W0, 30.0, sample_dt=0.5, **TIGHT)
    scale = np.max(np.abs(a.omega))
    assert np.max(np.abs(a.omega - b.omega)) < 1e-9 * scale
    assert np.max(np.abs(a.device_states[:, 0] - b.wheel_speed[:, 0])) < 1e-9 * scale
    assert np.max(np.abs(a.dissipated() - b.dissipated())) < 1e-9 * a.energy()[0]
    assert np.max(np.abs(a.energy() - b.energy())) < 1e-9 * a.energy()[0]


def test_ring_damper_major_axis_rule_and_energy_balance():
    sc = polhode.Spacecraft(HUB, devices=[polhode.RingDamper((1.0, 0.0, 0.0), 0.004, 0.05),
                                          polhode.RingDamper((0.0, 1.0, 0.0), 0.004, 0.05)])
    traj = polhode.simulate(sc, W0, 200.0, sample_dt=2.0, **TIGHT)
    H = traj.angular_momentum("inertial")
    assert np.max(np.linalg.norm(H - H[0], axis=1)) < 1e-10 * np.linalg.norm(H[0])
    T = traj.energy()
    assert np.max(np.abs(T - T[0] + traj.dissipated())) < 1e-10 * T[0]
    H_B = traj.angular_momentum("body")[-1]
    assert abs(H_B[2]) < 0.02 * np.linalg.norm(H_B)      # no longer about the minor axis z
    assert T[-1] < 0.25 * T[0]                            # near the floor I_3 / I_1 = 0.2


@pytest.mark.slow
def test_fuel_ball_through_the_interface_is_the_built_in_one():
    fb = polhode.FuelBall(0.002, 0.0005, rate=(0.1, -0.2, 0.05))
    built_in = polhode.simulate(polhode.Spacecraft(HUB, damper=fb), W0, 30.0, sample_dt=0.5,
                                **TIGHT)
    device = polhode.simulate(polhode.Spacecraft(HUB, devices=[fb]), W0, 30.0, sample_dt=0.5,
                              **TIGHT)
    scale = np.max(np.abs(built_in.omega))
    assert np.max(np.abs(built_in.omega - device.omega)) < 1e-9 * scale
    assert np.max(np.abs(built_in.damper_rate - device.device_states)) < 1e-9 * scale
    T = built_in.energy()[0]
    assert np.max(np.abs(built_in.dissipated() - device.dissipated())) < 1e-9 * T
    assert np.max(np.abs(built_in.energy() - device.energy())) < 1e-9 * T
    # two equal tanks are one tank with twice J and Delta (sigma' depends on Delta / J)
    two = polhode.simulate(polhode.Spacecraft(HUB, devices=[fb, fb]), W0, 30.0, sample_dt=0.5,
                           **TIGHT)
    one = polhode.simulate(polhode.Spacecraft(HUB, damper=polhode.FuelBall(
        0.004, 0.001, rate=fb.rate)), W0, 30.0, sample_dt=0.5, **TIGHT)
    assert np.max(np.abs(two.omega - one.omega)) < 1e-9 * scale


@pytest.mark.slow      # compiles both batch engines for this device class (20-40 s)
def test_batch_engines_and_rk4():
    sc = polhode.Spacecraft(HUB, devices=[polhode.RingDamper((1.0, 0.0, 0.0), 0.004, 0.0002),
                                          polhode.FuelBall(0.002, 0.0005)])
    rk4 = polhode.simulate(sc, W0, 2.0, method="rk4", dt=1e-4, sample_dt=2.0)
    W = np.tile(W0, (65, 1)) * (1.0 + 1e-3 * np.arange(65))[:, None]
    soa = batch.simulate(sc, W, 2.0, dt=1e-4, reduce=("final",))
    one = batch.simulate(sc, W[:1], 2.0, dt=1e-4, reduce=("final",))
    assert np.array_equal(soa.final_omega[0], one.final_omega[0])
    assert np.array_equal(one.final_omega[0], rk4.omega[-1])


def test_linearisation_minor_axis_is_unstable_major_is_not():
    ring = polhode.RingDamper((1.0, 0.0, 0.0), 0.004, 0.0002)
    minor = polhode.stability.linearize(polhode.Spacecraft(HUB, devices=[ring]), [0, 0, 78.5])
    assert minor.verdict == "unstable"
    major = polhode.stability.linearize(polhode.Spacecraft([0.02, 0.1, 0.12], devices=[ring]),
                                        [0, 0, 78.5])
    assert major.verdict != "unstable"


@pytest.mark.parametrize("kwargs, match", [
    (dict(axis=(0, 0, 0), inertia=0.004, damping=0.1), "ring_damper.axis"),
    (dict(axis=(1, 0, 0), inertia=0.0, damping=0.1), "ring_damper.inertia"),
    (dict(axis=(1, 0, 0), inertia=0.004, damping=0.0), "ring_damper.damping"),
    (dict(axis=(1, 0, 0), inertia=0.004, damping=0.1, rate0=np.inf), "ring_damper.rate0")])
def test_ring_damper_bad_parameters(kwargs, match):
    with pytest.raises(ValueError, match=match):
        polhode.RingDamper(**kwargs)


def test_devices_larger_than_the_hub_are_refused():
    with pytest.raises(ValueError, match=r"devices\[0\]: ring_damper.inertia: J = 0.03"):
        polhode.Spacecraft(HUB, devices=[polhode.RingDamper((0, 0, 1), 0.03, 0.1)])
    with pytest.raises(ValueError, match=r"devices\[1\]: fuel_ball.inertia"):
        polhode.Spacecraft(HUB, devices=[polhode.FuelBall(0.002, 0.1), polhode.FuelBall(0.03, 1)])
    with pytest.raises(ValueError, match="devices: at their initial states"):
        polhode.Spacecraft(HUB, devices=[polhode.FuelBall(0.015, 0.1), polhode.FuelBall(0.015, 1)])


def test_scenario_tables():
    from polhode import scenario as S
    text = """
[spacecraft]
inertia = [0.1, 0.1, 0.02]
[[spacecraft.ring_dampers]]
axis = [1, 0, 0]
inertia = 0.004
damping = 0.0002
[[spacecraft.fuel_balls]]
inertia = 0.002
viscosity = 0.0005
rate = [0.1, 0.0, 0.0]
[initial]
omega = [0.4, 0.0, "750rpm"]
[simulation]
t_final = 1.0
"""
    devs = S.loads(text).spacecraft.devices
    assert devs[0] == polhode.RingDamper((1.0, 0.0, 0.0), 0.004, 0.0002)
    assert isinstance(devs[-1], polhode.FuelBall) and devs[-1].rate.tolist() == [0.1, 0.0, 0.0]
    assert (devs[-1].inertia, devs[-1].viscosity) == (0.002, 0.0005)
    with pytest.raises(S.ScenarioError, match=r"^spacecraft.ring_dampers\[0\].damping: "):
        S.loads(text.replace("damping = 0.0002", "damping = -1"))
    with pytest.raises(S.ScenarioError, match=r"^spacecraft.fuel_balls\[0\].inertia: "):
        S.loads(text.replace("inertia = 0.002", "inertia = 0.0"))
