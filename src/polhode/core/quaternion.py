"""Quaternion kernels on plain float64 arrays (scalar first, Hamilton product).

No validation here: callers pass unit quaternions of shape (4,). See docs/conventions.md.
The attitude quaternion ``q`` = ``q_NB`` maps body components to inertial ones:
``v_N = q ⊗ v_B ⊗ q*``.
"""
from __future__ import annotations

import math

import numpy as np

from .._jit import kernel


@kernel
def qmul(p, q, out):
    """Hamilton product ``out = p ⊗ q`` (all (4,), scalar first). ``out`` may alias neither."""
    p0, p1, p2, p3 = p[0], p[1], p[2], p[3]
    q0, q1, q2, q3 = q[0], q[1], q[2], q[3]
    out[0] = p0 * q0 - p1 * q1 - p2 * q2 - p3 * q3
    out[1] = p0 * q1 + p1 * q0 + p2 * q3 - p3 * q2
    out[2] = p0 * q2 - p1 * q3 + p2 * q0 + p3 * q1
    out[3] = p0 * q3 + p1 * q2 - p2 * q1 + p3 * q0


@kernel
def qnormalize(q):
    """Normalise ``q`` in place to unit norm."""
    n = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    q[0] /= n
    q[1] /= n
    q[2] /= n
    q[3] /= n


@kernel
def qdot(q, w, out):
    """Quaternion kinematics ``out = ½ q ⊗ [0, w]`` with ``w = omega_BN_B`` (rad/s)."""
    q0, q1, q2, q3 = q[0], q[1], q[2], q[3]
    out[0] = 0.5 * (-q1 * w[0] - q2 * w[1] - q3 * w[2])
    out[1] = 0.5 * (q0 * w[0] + q2 * w[2] - q3 * w[1])
    out[2] = 0.5 * (q0 * w[1] - q1 * w[2] + q3 * w[0])
    out[3] = 0.5 * (q0 * w[2] + q1 * w[1] - q2 * w[0])


@kernel
def rotate_body_axis(q, axis, angle):
    """In place ``q <- q ⊗ [cos(angle/2), sin(angle/2) e_axis]``: rotate B about its own axis.

    ``axis`` is 0, 1 or 2 (principal axis 1, 2, 3); ``angle`` in rad, right-handed.
    """
    c = math.cos(0.5 * angle)
    s = math.sin(0.5 * angle)
    q0, q1, q2, q3 = q[0], q[1], q[2], q[3]
    if axis == 0:
        q[0] = q0 * c - q1 * s
        q[1] = q1 * c + q0 * s
        q[2] = q2 * c + q3 * s
        q[3] = q3 * c - q2 * s
    elif axis == 1:
        q[0] = q0 * c - q2 * s
        q[1] = q1 * c - q3 * s
        q[2] = q2 * c + q0 * s
        q[3] = q3 * c + q1 * s
    else:
        q[0] = q0 * c - q3 * s
        q[1] = q1 * c + q2 * s
        q[2] = q2 * c - q1 * s
        q[3] = q3 * c + q0 * s


@kernel
def body_to_inertial(q, v_B, out):
    """``out = C_NB v_B`` for the unit quaternion ``q = q_NB``."""
    q0, q1, q2, q3 = q[0], q[1], q[2], q[3]
    x, y, z = v_B[0], v_B[1], v_B[2]
    # t = 2 (qv x v)
    tx = 2.0 * (q2 * z - q3 * y)
    ty = 2.0 * (q3 * x - q1 * z)
    tz = 2.0 * (q1 * y - q2 * x)
    out[0] = x + q0 * tx + (q2 * tz - q3 * ty)
    out[1] = y + q0 * ty + (q3 * tx - q1 * tz)
    out[2] = z + q0 * tz + (q1 * ty - q2 * tx)


@kernel
def inertial_to_body(q, v_N, out):
    """``out = C_BN v_N`` for the unit quaternion ``q = q_NB``."""
    qc = np.empty(4)
    qc[0] = q[0]
    qc[1] = -q[1]
    qc[2] = -q[2]
    qc[3] = -q[3]
    body_to_inertial(qc, v_N, out)
