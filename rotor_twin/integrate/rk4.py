"""The classical Runge–Kutta (RK4) step that the compiled block kernels are built from.

A model writes its right-hand side once, as a numba function on a *tuple* state (scalars, no
arrays: numba keeps them in registers)::

    f(y, e, k) -> dy/dt            y, dy/dt: UniTuple(float64, m)

``e`` is the model's driven input at the stage time (e.g. the speed and the phase of a forcing,
whatever the right-hand side reads that is not a state), ``k`` its constants (a tuple unpacked
once per block from the packed parameter vector). The building blocks below take ``f`` (and the
tangent map ``jv``) as a first-class argument; a model's kernel is an
``@njit(cache=True, nogil=True)`` function that calls them with its equations as module
globals, so numba compiles one specialised, cached kernel per model with the right-hand side
inlined (a closure made by a factory function would not be cached).

* :func:`rk4_step`: one RK4 step ``y -> y + h/6 (k1 + 2 k2 + 2 k3 + k4)`` with the driven
  input at the start, the middle and the end of the step given by the caller (the caller owns
  the time: a speed ramp via :func:`rotor_twin.integrate.ramp.ramp_speed`, a forcing phase, ...);
* :func:`rk4_tangent_step`: the same step on the state and one tangent vector ``v' = J(y) v``
  (``jv(y, v, e, k) -> J(y) v``), the building block of Benettin's method;
* :func:`benettin`: the largest Lyapunov exponent from repeated tangent steps with
  renormalisation;
* :func:`axpy`, :func:`quotient`, :func:`sum_of_squares`: the elementwise tuple arithmetic
  they use (``y + a k``, ``v / d``, ``Σ v_q²``), written out element by element in the order of
  an array loop, so a tuple kernel gives the same numbers as the same steps on arrays.
"""
from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit, types
from numba.extending import intrinsic

__all__ = ["axpy", "benettin", "quotient", "rk4_step", "rk4_tangent_step", "sum_of_squares"]


def _float_tuple(t: Any) -> bool:
    return isinstance(t, types.UniTuple) and isinstance(t.dtype, types.Float)


def _axpy_typing(typingctx, y, a, k):
    """``y + a k`` elementwise (y, k: tuples of floats of one length, a: float)."""
    if not (_float_tuple(y) and y == k and isinstance(a, types.Float)):
        return None

    def codegen(context, builder, sig, args):
        ty, ta, tk = args
        ta = context.cast(builder, ta, sig.args[1], y.dtype)
        out = context.get_constant_undef(y)
        for i in range(y.count):
            yi = builder.extract_value(ty, i)
            ki = builder.extract_value(tk, i)
            out = builder.insert_value(out, builder.fadd(yi, builder.fmul(ta, ki)), i)
        return out

    return y(y, a, k), codegen


def _quotient_typing(typingctx, v, d):
    """``v / d`` elementwise (v: tuple of floats, d: float)."""
    if not (_float_tuple(v) and isinstance(d, types.Float)):
        return None

    def codegen(context, builder, sig, args):
        tv, td = args
        td = context.cast(builder, td, sig.args[1], v.dtype)
        out = context.get_constant_undef(v)
        for i in range(v.count):
            out = builder.insert_value(out, builder.fdiv(builder.extract_value(tv, i), td), i)
        return out

    return v(v, d), codegen


# numba intrinsics: the typing function takes numba's typing context first, the compiled call
# does not; typed Any so that mypy does not read the typing signature as the call signature
axpy: Any = intrinsic(_axpy_typing)
axpy.__doc__ = _axpy_typing.__doc__
quotient: Any = intrinsic(_quotient_typing)
quotient.__doc__ = _quotient_typing.__doc__


@njit(inline="always")
def sum_of_squares(v):  # pragma: no cover
    """``Σ v_q²`` summed in index order from 0.0 (as ``np.sum(v * v)`` on an array)."""
    acc = 0.0
    for q in range(len(v)):
        acc += v[q] * v[q]
    return acc


@njit(inline="always")
def rk4_step(f, y, h, ea, em, ee, k):  # pragma: no cover
    """One classical RK4 step of ``y' = f(y, e, k)`` with step ``h``.

    ``ea``, ``em``, ``ee``: the driven input at the start, the middle (stages 2 and 3) and the
    end of the step. Returns the new state tuple.
    """
    hh = 0.5 * h
    k1 = f(y, ea, k)
    k2 = f(axpy(y, hh, k1), em, k)
    k3 = f(axpy(y, hh, k2), em, k)
    k4 = f(axpy(y, h, k3), ee, k)
    return axpy(y, h / 6.0, axpy(axpy(axpy(k1, 2.0, k2), 2.0, k3), 1.0, k4))


@njit(inline="always")
def rk4_tangent_step(f, jv, y, v, h, ea, em, ee, k):  # pragma: no cover
    """One RK4 step of the state ``y' = f(y, e, k)`` and a tangent vector ``v' = J(y) v``.

    ``jv(y, v, e, k)`` returns ``J(y) v``; the stages are those of :func:`rk4_step`, the tangent
    evaluated at the same stage states. Returns ``(y, v)`` after the step.
    """
    hh = 0.5 * h
    k1 = f(y, ea, k)
    l1 = jv(y, v, ea, k)
    y2 = axpy(y, hh, k1)
    v2 = axpy(v, hh, l1)
    k2 = f(y2, em, k)
    l2 = jv(y2, v2, em, k)
    y3 = axpy(y, hh, k2)
    v3 = axpy(v, hh, l2)
    k3 = f(y3, em, k)
    l3 = jv(y3, v3, em, k)
    y4 = axpy(y, h, k3)
    v4 = axpy(v, h, l3)
    k4 = f(y4, ee, k)
    l4 = jv(y4, v4, ee, k)
    h6 = h / 6.0
    return (axpy(y, h6, axpy(axpy(axpy(k1, 2.0, k2), 2.0, k3), 1.0, k4)),
            axpy(v, h6, axpy(axpy(axpy(l1, 2.0, l2), 2.0, l3), 1.0, l4)))


@njit(inline="always")
def benettin(f, jv, inputs, y, v, h, n_steps, renorm_every, k, d):  # pragma: no cover
    """Largest Lyapunov exponent by Benettin's method: RK4 on the state and one tangent vector.

    Algorithm (Benettin et al. 1980): integrate ``y' = f(y, e, k)`` and ``v' = J(y) v`` with
    :func:`rk4_tangent_step` for ``n_steps`` steps of ``h``; every ``renorm_every`` steps add
    ``log |v|`` to a sum and rescale ``v`` to unit length; the exponent is the sum (with the last
    ``log |v|``) over ``n_steps h``. ``inputs(y, h, k, d) -> (ea, em, ee)`` gives the driven
    input of the three stages of the step that starts at ``y`` (``d``: what the driven input is
    made from, e.g. a constant speed). Choose ``renorm_every`` so that |v|
    cannot overflow between renormalisations (any choice gives the same limit).

    Returns ``(lambda, finite, y)``: the exponent in 1/(time unit of ``f``), False (and lambda
    0) if |v| became non-finite or zero, and the state at the end.
    """
    nv = np.sqrt(sum_of_squares(v))
    v = quotient(v, nv)
    acc = 0.0
    for i in range(n_steps):
        ea, em, ee = inputs(y, h, k, d)
        y, v = rk4_tangent_step(f, jv, y, v, h, ea, em, ee, k)
        if (i + 1) % renorm_every == 0:
            nv = np.sqrt(sum_of_squares(v))
            if not np.isfinite(nv) or nv == 0.0:
                return 0.0, False, y
            acc += np.log(nv)
            v = quotient(v, nv)
    nv = np.sqrt(sum_of_squares(v))
    acc += np.log(nv)
    return acc / (n_steps * h), True, y


@njit(inline="always")
def rk4_step_from(f, y, k1, h, ea, em, ee, k):  # pragma: no cover
    """:func:`rk4_step` with the first stage ``k1 = f(y, ea, k)`` given by the caller.

    For kernels that evaluate ``f`` at the start of the step anyway (a step-size rule that
    reads the derivative, a first-same-as-last reuse): the same step, one evaluation fewer.
    """
    hh = 0.5 * h
    k2 = f(axpy(y, hh, k1), em, k)
    k3 = f(axpy(y, hh, k2), em, k)
    k4 = f(axpy(y, h, k3), ee, k)
    return axpy(y, h / 6.0, axpy(axpy(axpy(k1, 2.0, k2), 2.0, k3), 1.0, k4))
