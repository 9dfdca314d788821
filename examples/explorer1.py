"""Explorer 1's flip, the numbers of docs/explorer1.md: ``python examples/explorer1.py``.

Reads ``examples/spacecraft/explorer1.toml`` (sourced and assumed parameters are listed there),
then for a range of whip damping ratios: the energy-sink time constant of the 750 rpm minor-axis
spin (quasi-rigid and linearised), and a simulation of the flip from a 1 deg nutation (DOP853,
rtol 1e-9) with the times at which the nutation passes 10, 45 and 89 deg. Last, the damping
ratio that a flip in one orbit (114.8 min) implies, checked by a run of its own. About two
minutes on one core.
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

import polhode
from polhode.assessment import description as spacecraft_file
from polhode.stability import energy_sink_time_constant
from polhode.units import rpm

FILE = Path(__file__).with_name("spacecraft") / "explorer1.toml"
ORBIT_MIN = 114.8                      # orbital period, min (NSSDC)
NUTATION0_DEG = 1.0                    # assumed tip-off nutation at separation
ZETA_FILE = 0.003                      # the damping ratio of the file's whips


def explorer(zeta: float = ZETA_FILE) -> polhode.Spacecraft:
    """The file's Explorer 1 with its whips' damping scaled to the modal damping ratio zeta."""
    desc = spacecraft_file.load(FILE)
    whips = [dataclasses.replace(d, damping=d.damping * zeta / ZETA_FILE) for d in desc.devices]
    return polhode.Spacecraft(desc.inertia_B, devices=whips)


def initial_rates(sc: polhode.Spacecraft, spin: float, nutation: float) -> np.ndarray:
    """Body rates with the spin ``spin`` about axis 3 and H tilted by ``nutation`` (rad) from it."""
    I1, _, I3 = np.diag(sc.locked_inertia)
    return np.array([I3 * spin * math.tan(nutation) / I1, 0.0, spin])


def flip(sc: polhode.Spacecraft, spin: float, t_final: float) -> dict:
    """Simulate from a small nutation; the passage times of the nutation angle (min)."""
    traj = polhode.simulate(sc, initial_rates(sc, spin, math.radians(NUTATION0_DEG)), t_final,
                            rtol=1e-9, atol=1e-12, sample_dt=5.0)
    nu = np.degrees(traj.nutation(3))
    times = {a: float(np.interp(a, np.maximum.accumulate(nu), traj.t)) / 60 if nu.max() > a
             else None for a in (10, 45, 89)}
    energy, lost = traj.energy(), traj.dissipated()
    H = np.linalg.norm(traj.angular_momentum(), axis=1)
    rate = float(np.linalg.norm(traj.omega[-1]))
    return {"times_min": times, "final_rate_rev_s": rate / (2 * math.pi),
            "energy_balance": float(np.max(np.abs(energy - energy[0] + lost)) / energy[0]),
            "H_drift": float(np.max(np.abs(H - H[0])) / H[0])}


def main() -> None:
    spin = rpm(750)
    print(f"{'zeta':>6} {'tau_sink s':>10} {'tau_lin s':>10} {'10 deg':>7} {'45 deg':>7} "
          f"{'89 deg':>7}  (min)  final rev/s  energy balance")
    rows = {}
    for zeta in (0.001, 0.003, 0.01, 0.03):
        sc = explorer(zeta)
        es = energy_sink_time_constant(sc, 3, spin)
        run = flip(sc, spin, 6 * ORBIT_MIN * 60 * min(1.0, 0.001 / zeta * 1.5))
        rows[zeta] = (es, run)
        t = run["times_min"]
        print(f"{zeta:6.3f} {-es.time_constant:10.1f} {-es.linearized_time_constant:10.1f} "
              + " ".join(f"{t[a]:7.1f}" if t[a] else "      -" for a in (10, 45, 89))
              + f"  {run['final_rate_rev_s']:11.3f}  {run['energy_balance']:.1e}")
    es, run = rows[ZETA_FILE]
    zeta_orbit = ZETA_FILE * run["times_min"][89] / ORBIT_MIN
    check = flip(explorer(zeta_orbit), spin, 2 * ORBIT_MIN * 60)
    print(f"flip in one orbit ({ORBIT_MIN} min) implies zeta = {zeta_orbit:.4f}; "
          f"its run passes 89 deg at {check['times_min'][89]:.1f} min")
    I = np.diag(explorer().locked_inertia)
    print(f"locked moments {I.round(5).tolist()} kg m^2: H conserved gives a final spin of "
          f"{750 / 60 * I[2] / I[0]:.3f} rev/s about a transverse axis")


if __name__ == "__main__":
    main()
