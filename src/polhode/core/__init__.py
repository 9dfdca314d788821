"""Compiled primitives on plain float64 arrays, below every model: the state layout and the
structure code (:mod:`~polhode.core.layout`), quaternions, Euler angles, tables of commanded
values, the fused multiply-add and the kernels of the closed-form torque-free motion."""
