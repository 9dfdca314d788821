"""Several translating devices on one hub: their exact coupling through the moving centre of mass.

**The vehicle** (B components, SI). The *hub* is everything that moves with the body frame B:
the structure, the wheels and CMGs, the fuel ball's tank and fuel, the ring dampers' fluid,
the rigid part of a tank's liquid. Its mass is ``M_h`` (kg; the ``spacecraft_mass`` of every
translating device, the same number on each), its centre of mass ``O`` is the origin of every
device's position, and its inertia about ``O`` is ``I_h`` (kg m^2; ``Spacecraft.inertia``). A
*translating device* ``i`` (:attr:`polhode.models.interface.Model.translating`: a spring-mass
damper's mass, a pendulum's bob, a slosh mass, a hinged panel) has a moving mass ``m_i`` (kg)
whose centre is at ``rho_i`` (m) from ``O``, with ``u_i = rho_i' + w x rho_i`` (m/s; ``'`` the
rate relative to B) its velocity relative to ``O`` in N and ``a_i = (d u_i / dt)_N = rho_i'' +
w' x rho_i + 2 w x rho_i' + w x (w x rho_i)`` (m/s^2) its acceleration relative to ``O``. The
total mass is ``M = M_h + sum_i m_i``.

**Momentum and energy about the vehicle's centre of mass** (König's theorem; Hughes,
*Spacecraft Attitude Dynamics*, Wiley 1986 / Dover 2004, ch. 3, a system of particles about its
mass centre). The centre of mass is at ``c = sum_i m_i rho_i / M`` from ``O``, its velocity
relative to ``O`` is ``c_dot = sum_i m_i u_i / M``; with the orbital motion of the centre of mass
taken out, the rotational energy and the angular momentum about it are::

    T = 1/2 w . I_h w + sum_i [1/2 m_i |u_i|^2 + (rotation of i)] - 1/2 M |c_dot|^2
      = 1/2 w . I_h w + 1/2 sum_ij M_ij u_i . u_j + ...                              [J]
    H = I_h w + sum_i m_i rho_i x u_i - M c x c_dot + ... = I_h w + sum_ij M_ij rho_i x u_j + ...
                                                                                     [N m s]
    M_ij = m_i delta_ij - m_i m_j / M                                                  [kg]

Basilisk computes the same two sums (``totRotEnergy``, ``totRotAngMomPntC_N``:
``Spacecraft::computeEnergyMomentum``, the effectors' contributions less ``1/2 m_sc |c_dot|^2``
and ``m_sc c x c_dot``). For one device ``M_11 = m M_h / (m + M_h)``, the reduced mass ``mu``
that each device's own equations use (:func:`polhode.models.interface.reduced_mass`; the two-body
reduction, Hughes ch. 8). With N >= 2 each device still gives ``mu_i = m_i M_h / (m_i + M_h)``
and the rest of the matrix, ``dM = M - diag(mu)``, couples them::

    dM_ii = m_i^2 (sum_{j != i} m_j) / ((m_i + M_h) M),    dM_ij = -m_i m_j / M  (i != j)  [kg]

(:func:`mass_matrix_correction`; exactly zero for one device), so ``H = H_devices + dH`` and
``T = T_devices + dT`` with ``dH = sum_ij dM_ij rho_i x u_j`` and ``dT = 1/2 sum_ij dM_ij u_i .
u_j``: the cross terms ``-m_i m_j u_i . u_j / M`` of issue #32 and the change of each device's
own coefficient from ``mu_i`` to ``M_ii``.

**Equations of motion.** Lagrange's equations of ``T - V`` (the body rates as quasi-velocities,
so that the body's equation is Euler's law ``(dH/dt)_N = M_ext``; Meirovitch, *Methods of
Analytical Dynamics*, 1970, ch. 4). The part ``dT`` adds to device i's equations the
generalized force of a force ``phi_i`` at its mass (``T_i^T phi_i``, ``T_i = d rho_i / d q_i``)
and to the body's equation ``(d dH / dt)_N = sum_ij dM_ij rho_i x a_j = -sum_i rho_i x phi_i``
(the terms ``sum_ij dM_ij u_i x u_j`` cancel, ``dM`` being symmetric), with::

    phi_i = -sum_j dM_ij a_j = -nu_i a_i - m_i g,    nu_i = m_i - mu_i = m_i^2 / (m_i + M_h),
    g = -sum_j m_j a_j / M                                                    [N, kg, m/s^2]

``g`` being the acceleration of the hub's centre of mass in N (the vehicle's centre of mass is
still) and ``mu_i a_i - phi_i = m_i (a_i + g)`` the true force on the mass. Each device
eliminates its own accelerations (:mod:`polhode.models.interface`, its ``coupling``): ``a_i =
c_i + K_i w' + C_i phi_i``. In terms of its mass matrix ``[[A_ww, A_wq], [A_qw, A_qq]]`` (body
rate, own coordinates) that is ``K_i = [rho_i x]^T - T_i A_qq^-1 A_qw`` (m) and ``C_i = T_i
A_qq^-1 T_i^T`` (1/kg), and the body's row, whose share of ``phi_i`` is ``[rho_i x] phi_i - A_wq
A_qq^-1 T_i^T phi_i``, changes by ``K_i^T phi_i`` (the mass matrix is symmetric). With ``R_i =
(Id + nu_i C_i)^-1`` (which turns the device's reduced mass back into its whole mass: ``R_i C_i
= P_i / m_i`` for a point mass, ``P_i`` the projector on its free directions), ``a_i = R_i (c_i
+ K_i w' - m_i C_i g)``, and the body's equation (the devices' own ``A_d``, ``b_d`` of the
interface, ``A`` the built-in effective mass matrix) and ``M g = -sum_i m_i a_i`` are six
symmetric equations for ``w'`` and ``g``::

    [A - sum_d A_d + sum_i nu_i K_i^T R_i K_i   sum_i m_i K_i^T R_i       ] [w']
    [sum_i m_i R_i K_i                          M Id - sum_i m_i^2 R_i C_i] [g ]

        = [M_ext - w x H_builtin + sum_d b_d - sum_i nu_i K_i^T R_i c_i]      [N m]
          [-sum_i m_i R_i c_i                                          ]      [N]

(for point masses the lower right block is ``M_h Id + sum_i m_i (Id - P_i)``), solved at each
evaluation by Gaussian elimination with partial pivoting (:func:`solve_dense`); then
``phi_i``, each device's state derivatives are its own (given ``w'``) plus ``D_i phi_i`` and the
motor power gains ``pi_i . phi_i`` (W; a device carried by a rotor,
:mod:`polhode.models.on_rotor`). This is Basilisk's back-substitution (Allard, Schaub &
Piggott, "General hinged solar panel dynamics approximating first-order spacecraft flexing",
AAS 16-156, 2016; the ``LinearSpringMassDamper`` module's documentation,
Basilisk-LINEARSPRINGMASSDAMPER-20180102): its unknowns are the hub's translational and
rotational accelerations, its effectors carry their whole masses. polhode's devices carry their
reduced masses (exact alone), so that one device keeps the equations it had, bit for bit: this
system is formed only for two or more translating devices on a hub of finite mass, at the cost
of O(N) 3x3 products and one 6x6 solve per evaluation.

In the kernels ``dH = sum_i nu_i rho_i x u_i - (sum_i m_i rho_i) x (sum_i m_i u_i) / M`` and
``dT = 1/2 sum_i nu_i |u_i|^2 - |sum_i m_i u_i|^2 / (2 M)`` (the same sums, in O(N);
Basilisk's ``- m_sc c x c_dot`` and ``- 1/2 m_sc |c_dot|^2``).

Checks: ``tests/test_device_coupling.py`` (a Newton-Euler model with the hub's translation
integrated in N by scipy, momentum and energy balance, Basilisk's three-damper scenario).
"""
from __future__ import annotations

import numpy as np

from .._jit import kernel
from .interface import CP_POSITION, CP_VELOCITY


def translating(devices) -> list[int]:
    """The indices of the translating devices among ``devices``."""
    return [i for i, d in enumerate(devices) if getattr(type(d), "translating", False)]


def hub_mass(devices) -> float | None:
    """The hub's mass ``M_h`` (kg) that the translating devices give, None for a heavy hub (or
    none translates). Raises, naming ``devices[i].spacecraft_mass``, unless they all give the
    same number or all None: it is one hub's mass, not the rest of the vehicle as seen by each
    device."""
    found: list[tuple[int, float | None]] = []
    for i in translating(devices):
        m, M = devices[i].translating_masses()
        if not (np.isfinite(m) and m > 0):
            raise ValueError(f"devices[{i}].mass: a translating device's moving mass must be a "
                             f"positive number of kg, got {m!r}")
        found.append((i, None if M is None else float(M)))
    if not found:
        return None
    i0, M0 = found[0]
    for i, M in found[1:]:
        if (M is None) != (M0 is None) or (M is not None and M0 is not None
                                           and abs(M - M0) > 1e-12 * max(abs(M0), abs(M))):
            raise ValueError(
                f"devices[{i}].spacecraft_mass: {M!r} kg, but devices[{i0}].spacecraft_mass is "
                f"{M0!r} kg: every translating device of one spacecraft gives the same hub mass "
                "(the spacecraft without the moving masses of all its translating devices), or "
                "None on all of them for a hub much heavier than the devices")
    return M0


def coupled(devices) -> list[int]:
    """The indices of the devices coupled through the centre of mass: the translating ones when
    two or more share a hub of finite mass, else none (their own equations are then exact)."""
    points = translating(devices)
    return points if len(points) >= 2 and hub_mass(devices) is not None else []


def kernel_masses(devices) -> np.ndarray:
    """What the kernels read of the coupling (kg): ``[M, m_1, nu_1, m_2, nu_2, ...]`` over the
    coupled devices (:func:`coupled`; ``nu_i = m_i^2 / (m_i + M_h)``), empty without coupling."""
    points = coupled(devices)
    if not points:
        return np.zeros(0)
    found = hub_mass(devices)
    assert found is not None        # coupled: a hub of finite mass
    Mh = float(found)
    m = [float(devices[i].translating_masses()[0]) for i in points]
    out = [Mh + float(np.sum(m))]
    for mi in m:
        out += [mi, mi * mi / (mi + Mh)]
    return np.array(out)


def mass_matrix_correction(devices) -> tuple[list[int], np.ndarray]:
    """``(points, dM)``: the translating devices coupled through the centre of mass (their
    indices in ``devices``) and ``dM = M - diag(mu)`` (kg, len(points) square; module
    docstring). Empty when fewer than two translate or the hub is heavy (``spacecraft_mass``
    None): the devices' own reduced-mass equations are then exact."""
    points = coupled(devices)
    if not points:
        return [], np.zeros((0, 0))
    found = hub_mass(devices)
    assert found is not None        # coupled: a hub of finite mass
    Mh = float(found)
    m = np.array([devices[i].translating_masses()[0] for i in points], dtype=float)
    total = Mh + float(np.sum(m))
    n = len(m)
    dM = -np.outer(m, m) / total
    for i in range(n):
        others = float(np.sum(np.delete(m, i)))
        dM[i, i] = m[i] * m[i] * others / ((m[i] + Mh) * total)
    return points, dM


def point_states(devices, states, omega):
    """``(rho, u)`` (n, k, 3) of the ``k`` coupled devices at the samples ``omega`` (n, 3) and
    the devices' states ``states`` (n, all device states), from their ``coupling``."""
    points = coupled(devices)
    starts = np.cumsum([0] + [len(type(d).states) for d in devices])
    omega = np.ascontiguousarray(omega, dtype=float)
    n = len(omega)
    rho = np.zeros((n, len(points), 3))
    u = np.zeros((n, len(points), 3))
    for k, i in enumerate(points):
        dev = devices[i]
        fn = dev.compiled().coupling
        p = np.ascontiguousarray(dev.parameter_values(), dtype=float)
        x = np.ascontiguousarray(states[:, starts[i]:starts[i + 1]], dtype=float)
        out = np.zeros(dev.compiled().n_coupling)
        for s in range(n):
            fn(0.0, x[s], p, omega[s], out)
            rho[s, k] = out[CP_POSITION:CP_POSITION + 3]
            u[s, k] = out[CP_VELOCITY:CP_VELOCITY + 3]
    return rho, u


def momentum_energy(devices, omega, states):
    """The coupling's shares of ``H_B`` (n, 3; N m s) and of the energy (n,; J) at the samples:
    ``dH = sum_ij dM_ij rho_i x u_j`` and ``dT = 1/2 sum_ij dM_ij u_i . u_j`` (module
    docstring), in the kernels' form (:func:`polhode.models.equations.momentum`): ``sum_i nu_i
    rho_i x u_i - (sum_i m_i rho_i) x (sum_i m_i u_i) / M`` and ``1/2 sum_i nu_i |u_i|^2 -
    |sum_i m_i u_i|^2 / (2 M)``; zeros without coupling."""
    omega = np.asarray(omega, dtype=float)
    n = len(omega)
    masses = kernel_masses(devices)
    if not masses.size:
        return np.zeros((n, 3)), np.zeros(n)
    M, m, nu = masses[0], masses[1::2], masses[2::2]
    rho, u = point_states(devices, states, omega)
    s = np.einsum("i,nic->nc", m, rho)
    p = np.einsum("i,nic->nc", m, u)
    dH = np.einsum("i,nic->nc", nu, np.cross(rho, u)) - np.cross(s, p) / M
    dT = 0.5 * np.einsum("i,nic,nic->n", nu, u, u) - 0.5 * np.einsum("nc,nc->n", p, p) / M
    return dH, dT


def locked_inertia(devices) -> np.ndarray:
    """The coupling's share of the locked inertia (kg m^2): ``d dH / d w`` with every device at
    its initial state, ``sum_ij dM_ij [rho_i x] [rho_j x]^T`` (symmetric); zeros without
    coupling."""
    points, dM = mass_matrix_correction(devices)
    if not points:
        return np.zeros((3, 3))
    x = np.concatenate([np.asarray(d.initial_state(), dtype=float) for d in devices])
    h, _ = momentum_energy(devices, np.vstack([np.zeros(3), np.eye(3)]), np.tile(x, (4, 1)))
    J = (h[1:] - h[0]).T
    return 0.5 * (J + J.T)


@kernel
def solve_dense(buf, zo, ro, n):
    """Solve ``Z x = r`` in place: ``Z`` (n x n, row-major) at ``buf[zo:]``, ``r`` at ``buf[ro:]``,
    overwritten by ``x``; Gaussian elimination with partial pivoting (Golub & Van Loan,
    *Matrix Computations*, 4th ed., 2013, alg. 3.4.1), about ``2 n^3 / 3`` flops."""
    for k in range(n):
        p = k
        big = abs(buf[zo + k * n + k])
        for i in range(k + 1, n):
            v = abs(buf[zo + i * n + k])
            if v > big:
                big = v
                p = i
        if p != k:
            for j in range(n):
                tmp = buf[zo + k * n + j]
                buf[zo + k * n + j] = buf[zo + p * n + j]
                buf[zo + p * n + j] = tmp
            tmp = buf[ro + k]
            buf[ro + k] = buf[ro + p]
            buf[ro + p] = tmp
        piv = buf[zo + k * n + k]
        for i in range(k + 1, n):
            f = buf[zo + i * n + k] / piv
            if f != 0.0:
                for j in range(k + 1, n):
                    buf[zo + i * n + j] -= f * buf[zo + k * n + j]
                buf[ro + i] -= f * buf[ro + k]
    for k in range(n - 1, -1, -1):
        s = buf[ro + k]
        for j in range(k + 1, n):
            s -= buf[zo + k * n + j] * buf[ro + j]
        buf[ro + k] = s / buf[zo + k * n + k]
