"""Nutation time constants by the quasi-rigid energy-sink method, for the spacecraft's own dampers.

The energy-sink method (Thomson & Reiter 1960; Hughes, *Spacecraft Attitude Dynamics*, 2nd ed.,
2004, ch. 5 and 7; Kaplan, *Modern Spacecraft Dynamics and Control*, 1976, ch. 6): the vehicle
moves as the rigid body with its dampers locked (inertia :attr:`polhode.Spacecraft.locked_inertia`),
so a small nutation about the spin axis ``a`` at rate ``n`` is the rigid one (slides 26, 32; with
a rotor of relative momentum ``h = I_R w_R`` held along ``a`` by its motor, the lecture's dual
spin, ``h = 0`` without)::

    dw_b = A cos(lam t),   dw_c = A beta sin(lam t)                              [rad/s]
    lam^2 = (n (I_a - I_b) + h)(n (I_a - I_c) + h) / (I_b I_c),
    beta = lam I_b / (n (I_a - I_c) + h)

each damper (on the body: the platform of a dual spinner) is driven by that motion and
dissipates, averaged over a nutation cycle, ``P = p A^2`` (W). ``H`` is kept; the motor holding
the rotor works at ``h (a . w')``, so the function that only the dampers change is ``E = T - h (a
. w)`` (``E' = -P``), and its excess over the pure spin at the same ``H`` is (exactly, to second
order) ``dE = kappa A^2`` with::

    kappa = I_b (n (I_a - I_b) + h) / (2 H),   H = I_a n + h                    [J s^2]

(``I_b (I_a - I_b) / (2 I_a)`` without a rotor). So ``d(kappa A^2)/dt = -p A^2``: the nutation
amplitude changes as ``exp(-t / tau)`` with::

    tau = 2 kappa / p        [s]: > 0 (decay), < 0 (growth)

the major-axis rule of slides 27-29 and the dual-spin energy-sink bands of slides 33-36
(``(n (I_a - I_k) + h) / (I_a n + h) > 0``, k = b, c; Iorillo 1965, Likins 1967 for dissipation
on the platform) with their rate. ``p`` is computed for any device of the model interface from
its own equations: linearised about its rest at the spin (central differences of its compiled
``rates``), the steady response to the phasor ``(b - i beta c) A
e^{i lam t}`` of the body rate and ``i lam`` times it of its derivative is ``x_hat = (i lam -
F_x)^-1 (F_w + i lam F_wd) w_hat``, and ``p = Re(z^H Q z) / 4`` with ``Q`` the Hessian of its
dissipated power in ``z = (x, w, w')``. Two or more translating devices on one hub of finite
mass (:mod:`polhode.models.coupling`) are driven together, ``x`` all their states: each one's
own equations (its reduced mass) plus the forces of the cross terms ``-m_i m_j u_i . u_j / M``
of the kinetic energy, through the hub's acceleration (:func:`coupled_rates`), so the exact
coupled kinetic energy; driven one by one they miss those terms, an error of the order of
``sum_(j != i) m_j / M`` in ``p`` (16 % for two 3 kg dampers on a 12 kg hub,
``tests/test_energy_sink.py``). A translating device on a rotor among them sees the nutation
at another frequency: the group is then driven one by one, and the result's note says so
with that size. Closed forms for two dampers (tested against it):

* **viscous ring** (:class:`polhode.RingDamper`, axis ``e``): ``p = c lam^2 |e x a|^2 /
  (2 (lam^2 + (c / J)^2))`` for an axisymmetric body (``|e x a|^2`` the ring axis's
  transverse part);
* **fuel ball** (:class:`polhode.FuelBall`, Rahn & Barba 1991): ``p = Delta lam^2 / ((lam +
  n)^2 + (Delta / J)^2)`` for an axisymmetric body, with the signed ``lam = n (I_a - I_t) /
  I_t`` (so ``lam + n = n I_a / I_t``: the transverse rate's turning rate seen from the fuel,
  which the spin's ``w x sigma`` adds to).

A damper carried by the rotor (:func:`polhode.models.on_rotor`, rotor speed ``Omega`` about
``a``) sees the nutation turn at ``lam_s - Omega`` (``lam_s`` the signed body-frame frequency,
``n (I_a - I_t) / I_t + h / I_t`` for a transverse moment ``I_t``): it is driven at that
frequency about its rest on the rotor spinning at ``n + Omega``, and its dissipation enters with
the weight ``lam_s / (lam_s - Omega)``, ``tau = 2 kappa / sum w p`` (Likins 1967: dissipation in
each body over the nutation frequency it sees); a negative weight destabilises. The vehicle
must then be nearly axisymmetric (:data:`AXISYMMETRY`), its locked inertia averaged over a turn
of the rotor; the equations are periodic, so the full model's value comes from the Floquet
exponents over a rotor turn (:func:`polhode.stability.floquet`) instead of an equilibrium's
eigenvalues.

The method neglects the dampers' reaction on the body's motion: it agrees with the eigenvalues
of the full model (:func:`polhode.stability.linearize`) as the dampers' share of the inertia
goes to zero and drifts from it for large dampers; :func:`energy_sink_time_constant` gives both
and their ratio, and says so when they differ by more than :data:`AGREEMENT` (``tests/
test_energy_sink.py`` states the agreement in the small-damper limit).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..models import coupling
from ..models.interface import CP_ACCELERATION, CP_COMPLIANCE, CP_K, CP_STATES_D
from ..models.on_rotor import OnRotor
from ..spacecraft import Spacecraft
from ._common import Report, fmt, signed_time_constant
from .floquet import floquet
from .linearization import linearize

#: Rotor turns integrated by the Floquet analysis that checks an estimate with rotor dampers.
FLOQUET_PERIODS = 50
#: A damper on a rotor: the vehicle's transverse moments may differ by this fraction of I_a (the
#: nutation the rotor sees is then taken as circular, an error of that order).
AXISYMMETRY = 1e-2
#: Relative difference between the energy-sink and the linearised time constants beyond which
#: the quasi-rigid approximation is said to fail (the dampers are too large for it).
AGREEMENT = 0.1


def ring_damper_power(inertia, damping, lam, transverse=1.0):
    """``p`` (W s^2 / rad^2) of a viscous ring of fluid moment ``inertia`` J (kg m^2) and
    viscous coefficient ``damping`` c (N m s) driven at the nutation frequency ``lam`` (rad/s)
    on an axisymmetric body; ``transverse`` is ``|e x a|^2`` of its axis (module docstring)."""
    r = damping / inertia
    return damping * lam * lam * transverse / (2.0 * (lam * lam + r * r))


def fuel_ball_power(inertia, viscosity, lam, rate):
    """``p`` (W s^2 / rad^2) of a fuel ball (``J`` kg m^2, ``Delta`` N m s) on an axisymmetric
    body spinning at ``rate`` n with the *signed* body-frame nutation frequency ``lam = n (I_a -
    I_t) / I_t`` (rad/s; negative for a minor-axis spin: the transverse rate turns backwards)."""
    r = viscosity / inertia
    return viscosity * lam * lam / ((lam + rate) ** 2 + r * r)


@dataclass(frozen=True, repr=False)
class EnergySinkResult(Report):
    """Result of :func:`energy_sink_time_constant` (SI units).

    Attributes
    ----------
    axis : tuple of 3 float
        The spin axis ``a``, body axes (a principal axis of the locked inertia).
    rate : float
        Spin rate ``n``, rad/s.
    moments : tuple of 3 float
        ``(I_a, I_b, I_c)`` of the locked inertia about the spin axis and the two transverse
        principal axes, kg m^2.
    nutation_frequency : float
        Body-frame nutation frequency ``lam``, rad/s.
    kappa : float
        Excess of ``E = T - h (a . w)`` per squared transverse-rate amplitude, J s^2.
    powers : tuple of float
        Each damper's ``p``, W s^2 (in the order of the spacecraft's devices, the built-in fuel
        ball last).
    weights : tuple of float
        Each damper's weight in ``sum w p``: 1 on the body (the platform), ``lam / (lam -
        Omega)`` on a rotor of speed ``Omega`` (the nutation frequency the rotor sees).
    time_constant : float
        ``tau = 2 kappa / sum w p``, s: positive for a decaying nutation, negative for a growing
        one, ``inf`` without dissipation.
    linearized_time_constant : float or None
        The same from the full model (with a damper on a rotor, from the Floquet exponents
        over a rotor turn: the largest growth, or the slowest decay) or else from its
        eigenvalues (:func:`linearized_nutation_time_constant`: the largest growth of any
        mode, or else the slowest decay near ``i lam``), ``-1 / Re s``, signed the same way,
        or None when no such real part is nonzero (no dissipation).
    ratio : float or None
        ``time_constant / linearized_time_constant``.
    notes : tuple of str
    """

    axis: tuple
    rate: float
    moments: tuple
    nutation_frequency: float
    kappa: float
    powers: tuple
    weights: tuple
    time_constant: float
    linearized_time_constant: float | None
    ratio: float | None
    notes: tuple = ()

    @property
    def kind(self) -> str:
        """'decay', 'growth' or 'none' (no dissipation)."""
        if not math.isfinite(self.time_constant):
            return "none"
        return "decay" if self.time_constant > 0 else "growth"

    def _title(self):
        return ("Energy-sink nutation time constant: spin about "
                f"[{', '.join(fmt(v) for v in self.axis)}]")

    def _rows(self):
        rows = [("body-frame nutation frequency", f"{fmt(self.nutation_frequency)} rad/s"),
                ("energy-sink time constant", signed_time_constant(self.time_constant))]
        if self.linearized_time_constant is not None:
            rows.append(("linearised full model",
                         signed_time_constant(self.linearized_time_constant)))
            rows.append(("ratio", fmt(self.ratio)))
        return rows

    def to_dict(self):
        return {"axis": self.axis, "rate": self.rate, "moments": list(self.moments),
                "nutation_frequency": self.nutation_frequency, "kappa": self.kappa,
                "powers": list(self.powers), "weights": list(self.weights), "kind": self.kind,
                "time_constant_s": (self.time_constant if math.isfinite(self.time_constant)
                                    else None),
                "linearized_time_constant_s": self.linearized_time_constant,
                "ratio": self.ratio, "notes": list(self.notes)}


def linearized_nutation_time_constant(eigenvalues, tol, lam):
    """The nutation time constant of a linearised full model, ``-1 / Re s`` in s (negative:
    the motion grows), or None when no mode near the nutation has a real part beyond ``tol``.

    The spin's stability is decided by every mode, not by the one nearest ``i lam``: a tuned
    damper splits the nutation into two modes at about the same frequency, one decaying (mostly
    the damper's) and one that may grow, and only the largest real part tells the spin's fate
    (Lyapunov's first method, slides 14-16). So: ``s`` is the eigenvalue with the largest real
    part when that is ``> tol`` (the growth); else, of the modes within ``0.05 lam`` of the one
    nearest ``i lam`` that decay, the slowest one (the nutation's envelope decays no faster than
    that; a weak damper's decay can lie below ``tol``, which bounds the growths only).
    ``eigenvalues`` in 1/s, ``lam`` in rad/s."""
    ev = np.asarray(eigenvalues, dtype=complex)
    if not ev.size:
        return None
    top = float(np.max(ev.real))
    if top > tol:
        return -1.0 / top
    d = np.abs(ev - 1j * lam)
    near = ev[(d <= float(np.min(d)) + 0.05 * lam) & (ev.real < 0.0)]
    if not near.size:
        return None
    return -1.0 / float(np.max(near.real))


def _dampers(spacecraft):
    devices = list(spacecraft.devices)
    if spacecraft.damper is not None:
        devices.append(spacecraft.damper)
    return devices


def _turn(e, psi):
    """Rotation by ``psi`` (rad) about the unit ``e`` (Rodrigues)."""
    K = np.array([[0.0, -e[2], e[1]], [e[2], 0.0, -e[0]], [-e[1], e[0], 0.0]])
    return np.eye(3) + math.sin(psi) * K + (1.0 - math.cos(psi)) * K @ K


def _steady_powers(rates, x0, n_e, w_hat, lam, what):
    """``p`` of each device of a group whose joint ``rates(x, w, wd) -> (x', P)`` (``P`` their
    dissipated powers, W) is driven by the body-rate phasor ``w_hat`` at ``lam`` about the
    group's rest ``x0`` at the spin ``n_e`` (module docstring); ``what`` names the group."""
    x0 = np.asarray(x0, dtype=float)
    nx = x0.size
    z0 = np.concatenate([x0, n_e, np.zeros(3)])
    scale = max(float(np.max(np.abs(n_e))), 1e-12)

    def at(z):
        return rates(z[:nx], z[nx:nx + 3], z[nx + 3:])

    dx0, _ = at(z0)
    steps = np.array([1e-6 * max(abs(v), 1.0) for v in x0] + [1e-6 * scale] * 6)
    F = np.empty((nx, nx + 6))
    for k in range(nx + 6):
        dz = np.zeros(nx + 6)
        dz[k] = steps[k]
        F[:, k] = (at(z0 + dz)[0] - at(z0 - dz)[0]) / (2.0 * steps[k])
    residual = float(np.max(np.abs(dx0))) if nx else 0.0
    if residual > 1e-8 * max(float(np.max(np.abs(F))), 1.0) * max(float(np.max(np.abs(x0))),
                                                                     scale, 1.0):
        raise ValueError(f"spacecraft.devices: {what} is not at rest at this spin (its state "
                         f"derivative {residual:.3g} at its initial state); give the initial "
                         "state of its equilibrium")
    Fx, Fw, Fwd = F[:, :nx], F[:, nx:nx + 3], F[:, nx + 3:]
    x_hat = np.linalg.solve(1j * lam * np.eye(nx) - Fx, (Fw + 1j * lam * Fwd) @ w_hat)
    z_hat = np.concatenate([x_hat, w_hat, 1j * lam * w_hat])
    # Hessians of the dissipated powers by central second differences (they are zero at rest)
    hs = 1e3 * steps
    m = nx + 6

    def power(z):
        return np.asarray(at(z)[1], dtype=float)

    p0 = power(z0)
    Q = np.empty((p0.size, m, m))
    for i in range(m):
        ei = np.zeros(m)
        ei[i] = hs[i]
        Q[:, i, i] = (power(z0 + ei) - 2.0 * p0 + power(z0 - ei)) / (hs[i] * hs[i])
        for j in range(i):
            ej = np.zeros(m)
            ej[j] = hs[j]
            Q[:, i, j] = Q[:, j, i] = (power(z0 + ei + ej) - power(z0 + ei - ej)
                                       - power(z0 - ei + ej) + power(z0 - ei - ej)) / (
                                           4.0 * hs[i] * hs[j])
    return [0.25 * float(np.real(np.conj(z_hat) @ q @ z_hat)) for q in Q]


def _steady_power(dev, n_e, w_hat, lam):
    """``p`` of one device driven by the body-rate phasor ``w_hat`` at ``lam`` about its rest
    at the spin ``n_e``, by its own equations (module docstring)."""
    def rates(x, w, wd):
        dx, power = dev.evaluate_rates(x, w, wd)
        return dx, power[2:]
    return _steady_powers(rates, dev.initial_state(), n_e, w_hat, lam, type(dev).__name__)[0]


def coupled_rates(devices, masses):
    """The joint ``rates(x, w, wd) -> (x', P)`` of translating devices coupled through the
    vehicle's centre of mass (:mod:`polhode.models.coupling`) for a prescribed body motion ``w``
    (rad/s), ``w'`` (rad/s^2): ``x`` their states one after the other, ``P`` (W) each one's
    dissipated power; ``masses`` :func:`polhode.models.coupling.kernel_masses` (kg).

    Each device's own rates (its reduced mass) plus ``D_i phi_i``, with the coupling forces
    ``phi_i = -nu_i a_i - m_i g`` (N) of the cross terms of the kinetic energy and the hub's
    acceleration ``g`` (m/s^2) from ``a_i = R_i (c_i + K_i w' - m_i C_i g)``, ``R_i = (Id + nu_i
    C_i)^-1``, and ``(M Id - sum_i m_i^2 R_i C_i) g = -sum_i m_i R_i (c_i + K_i w')``: the
    lower rows of the coupled system of :mod:`polhode.models.coupling` with ``w'`` given (the
    body's row is the rigid motion the energy-sink method prescribes). The dissipated powers
    depend on the states alone, so the coupling changes them only through the motion."""
    M, m, nu = float(masses[0]), masses[1::2], masses[2::2]
    starts = np.cumsum([0] + [len(type(d).states) for d in devices])

    def rates(x, w, wd):
        dx = np.empty(starts[-1])
        diss = np.empty(len(devices))
        Z, r, parts = M * np.eye(3), np.zeros(3), []
        for i, d in enumerate(devices):
            xi = x[starts[i]:starts[i + 1]]
            dxi, power = d.evaluate_rates(xi, w, wd)
            cp = d.evaluate_coupling(xi, w)
            c = cp[CP_ACCELERATION:CP_ACCELERATION + 3]
            K = cp[CP_K:CP_K + 9].reshape(3, 3)
            xx, yy, zz, xy, xz, yz = cp[CP_COMPLIANCE:CP_COMPLIANCE + 6]
            C = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
            D = cp[CP_STATES_D:].reshape(starts[i + 1] - starts[i], 3)
            R = np.linalg.inv(np.eye(3) + nu[i] * C)
            b = R @ (c + K @ wd)
            Z -= m[i] * m[i] * R @ C
            r -= m[i] * b
            parts.append((dxi, R @ C, D, b))
            diss[i] = power[2]
        g = np.linalg.solve(Z, r)
        for i, (dxi, RC, D, b) in enumerate(parts):
            phi = -nu[i] * (b - m[i] * RC @ g) - m[i] * g
            dx[starts[i]:starts[i + 1]] = dxi + D @ phi
        return dx, diss

    return rates


def energy_sink_time_constant(spacecraft: Spacecraft, axis, rate: float) -> EnergySinkResult:
    """The nutation time constant of a spin by the quasi-rigid energy-sink method, with the
    spacecraft's own dampers (module docstring), next to the linearised full model's.

    Parameters
    ----------
    spacecraft : Spacecraft
        With dampers: devices of the model interface and/or the built-in fuel ball, each at its
        rest at the spin (its initial state); at most one wheel, a constant-speed rotor on the
        spin axis (a dual spinner with its dampers on the platform); no CMGs or torques.
    axis : int or (3,) array_like
        The spin axis: 1, 2 or 3 (body axis x, y or z) or a body-axes direction; a principal
        axis of the locked inertia.
    rate : float
        Spin rate ``n``, rad/s, nonzero.
    """
    if not isinstance(spacecraft, Spacecraft):
        raise ValueError(f"spacecraft: expected a polhode.Spacecraft, got {spacecraft!r}")
    if spacecraft.cmgs or spacecraft.torques or len(spacecraft.wheels) > 1 or any(
            w.law != "constant_speed" for w in spacecraft.wheels):
        raise ValueError("spacecraft: the energy-sink method here treats a torque-free vehicle "
                         "with at most one constant-speed rotor on the spin axis (no CMGs, "
                         "torques or other wheels); use linearize for the rest")
    n = float(rate)
    if not (math.isfinite(n) and n != 0.0):
        raise ValueError(f"rate: a nonzero finite spin rate (rad/s), got {rate!r}")
    I = spacecraft.locked_inertia
    if isinstance(axis, (int, np.integer)) and not isinstance(axis, bool):
        if axis not in (1, 2, 3):
            raise ValueError(f"axis: 1, 2 or 3 (body axis x, y or z), got {axis}")
        a = np.eye(3)[int(axis) - 1]
    else:
        a = np.asarray(axis, dtype=float)
        if a.shape != (3,) or not np.all(np.isfinite(a)) or not np.linalg.norm(a) > 0:
            raise ValueError(f"axis: 1, 2, 3 or a nonzero body-axes direction, got {axis!r}")
        a = a / np.linalg.norm(a)
    off = I @ a - (a @ I @ a) * a
    if np.linalg.norm(off) > 1e-9 * np.linalg.norm(I):
        raise ValueError(f"axis: {a.tolist()} is not a principal axis of the locked inertia "
                         "(a spin about it is not steady)")
    moments, vectors = np.linalg.eigh(I)
    k = int(np.argmax(np.abs(vectors.T @ a)))
    b = vectors[:, (k + 1) % 3] - (vectors[:, (k + 1) % 3] @ a) * a
    b = b / np.linalg.norm(b)
    c = np.cross(a, b)                                  # (a, b, c) right-handed, principal
    Ia, Ib, Ic = (float(v @ I @ v) for v in (a, b, c))
    h = 0.0
    if spacecraft.wheels:
        wh = spacecraft.wheels[0]
        if abs(abs(float(np.asarray(wh.axis) @ a)) - 1.0) > 1e-9:
            raise ValueError("spacecraft.wheels: the rotor must lie along the spin axis")
        h = wh.inertia * wh.speed * float(np.sign(np.asarray(wh.axis) @ a))
    K = (n * (Ia - Ib) + h) * (n * (Ia - Ic) + h) / (Ib * Ic)
    if not K > 0:
        raise ValueError(f"axis: this spin is unstable rigid already (K = {K:.3g} rad^2/s^2: "
                         "the intermediate axis, or a rotor speed in the rigid unstable band), "
                         "or a tie: there is no nutation to damp")
    lam = math.sqrt(K)
    beta = lam * Ib / (n * (Ia - Ic) + h)
    kappa = 0.5 * Ib * (n * (Ia - Ib) + h) / (Ia * n + h)
    w_hat = b - 1j * beta * c
    powers, weights = [], []
    lam_s = math.copysign(lam, n * (Ia - Ib) + h)     # signed: the transverse rate's turning
    notes = []
    points = coupling.coupled(spacecraft.devices)
    joint = {}                            # device index -> p, the coupled ones on the body
    if points:
        on_body = [i for i in points if not isinstance(spacecraft.devices[i], OnRotor)]
        if len(on_body) < len(points):
            masses = [spacecraft.devices[i].translating_masses()[0] for i in points]
            total = coupling.kernel_masses(spacecraft.devices)[0]
            size = max(sum(masses) - mi for mi in masses) / total
            notes.append("translating devices on the rotor: each is driven with its own "
                         "reduced mass, without the coupling through the vehicle's centre of "
                         f"mass (of relative size sum_(j != i) m_j / M up to {size:.3g})")
        else:
            group = [spacecraft.devices[i] for i in points]
            x0 = np.concatenate([np.asarray(d.initial_state(), dtype=float) for d in group])
            joint = dict(zip(points, _steady_powers(
                coupled_rates(group, coupling.kernel_masses(spacecraft.devices)), x0, n * a,
                w_hat, lam, "the coupled group " + ", ".join(
                    f"devices[{i}] ({type(spacecraft.devices[i]).__name__})" for i in points)),
                strict=True))
    for k, d in enumerate(_dampers(spacecraft)):
        if k in joint:                                  # coupled through the centre of mass
            powers.append(joint[k])
            weights.append(1.0)
        elif isinstance(d, OnRotor):                    # carried by the rotor (Likins 1967)
            if abs(Ib - Ic) > AXISYMMETRY * Ia:
                raise ValueError("spacecraft.devices: a damper on the rotor is treated for a "
                                 "nearly axisymmetric vehicle only (|I_b - I_c| <= "
                                 f"{AXISYMMETRY:g} I_a, the nutation seen from the rotor a "
                                 f"circular motion); here |I_b - I_c| = {abs(Ib - Ic):.3g} kg m²")
            om = d.speed * float(np.asarray(d.axis) @ a)        # rotor rate about a
            C = _turn(np.asarray(d.axis), d.angle0)             # v_B = C v_R at t = 0
            lam_r = lam_s - om
            p_r = _steady_power(d.device, (n + om) * a, C.T @ (b - 1j * c), lam_r) if \
                lam_r != 0.0 else 0.0
            powers.append(p_r)
            weights.append(lam_s / lam_r if lam_r != 0.0 else 0.0)
        else:
            powers.append(_steady_power(d, n * a, w_hat, lam))
            weights.append(1.0)
    total = sum(p * wt for p, wt in zip(powers, weights, strict=True))
    tau = 2.0 * kappa / total if total != 0.0 else math.inf
    lin_tau = ratio = None
    rotors = {abs(d.speed) for d in spacecraft.devices if isinstance(d, OnRotor)}
    if rotors:                        # periodic: the Floquet exponents of one rotor turn
        if len(rotors) > 1 or 0.0 in rotors:
            return EnergySinkResult(tuple(float(v) for v in a), n, (Ia, Ib, Ic), lam, kappa,
                                    tuple(powers), tuple(weights), tau, None, None,
                                    tuple(notes))
        f = floquet(spacecraft, n * a, 2.0 * math.pi / rotors.pop(), periods=FLOQUET_PERIODS)
        ev = f.exponents[np.abs(f.exponents.real) > f.tol]
        if ev.size:
            g = float(np.max(ev.real))
            lin_tau = -1.0 / (g if g > 0 else float(np.max(ev.real[ev.real < 0])))
    else:
        lin = linearize(spacecraft, n * a)
        lin_tau = linearized_nutation_time_constant(lin.eigenvalues, lin.tol, lam)
    if lin_tau is not None:
        ratio = tau / lin_tau
        if abs(ratio - 1.0) > AGREEMENT:
            notes.append(f"the quasi-rigid energy-sink estimate differs from the linearised full "
                         f"model by {100 * abs(ratio - 1.0):.3g} %: the dampers are too large "
                         "for the approximation (their reaction changes the nutation); use the "
                         "linearised value")
    return EnergySinkResult(tuple(float(v) for v in a), n, (Ia, Ib, Ic), lam, kappa,
                            tuple(powers), tuple(weights), tau, lin_tau, ratio, tuple(notes))
