"""Dedicated compiled RK4 block integrator of the reduced dual rotor (issue #7).

Same equations, same RK4 steps and the same speed interpolation as the shared
:func:`rotor_twin.integrate.rk4.rk4_block` driving :func:`.rhs.dr_rhs` / :func:`.rhs.dr_out`
(the module docstring of :mod:`.rhs` gives the reduced Eq. (1)); only the arithmetic is
reorganised, so the two agree to round-off (``tests/test_dual_rotor_kernel.py``):

* **Damping and gyroscopics.** D(s) = C + s G_L + ω₂ G_H (built element by element exactly as
  in ``dr_rhs``) is rebuilt only when the stage speed changes: once per block at constant
  speed, per stage on a ramp (instead of three matrices read per product).
* **One fused product.** q'' = M x with x = (q, q', 1, f_Lx, f_Ly, f_Hx, f_Hy, F_x, F_y) and
  M = [−K; −D; Φᵀf_g; u_Lx; u_Ly; u_Hx; u_Hy; −T₀; −T₁] stored transposed (one contiguous
  row per entry of x, zero padded), accumulated four entries of x at a time over all r rows:
  the compiler vectorises this loop without reassociating any sum (no ``fastmath``). Two
  spare columns give T q' = dΔ/dt, so the stage displacements Δ = T q follow from the step's
  Δ without their own products. (Not used: Φᵀ K Φ = diag(ω_r²) − k_ref TᵀT would replace the
  stiffness product by r products, but the ~1e-13 max|K| off-diagonal residual of the
  Rayleigh–Ritz step is a ~1e-10 relative perturbation of the lowest modes: beyond the
  round-off agreement with the old path.)
* **No copies.** The state is held in a padded layout whose head is x itself; the stage
  vectors and the output product use the same layout.
* **Outputs.** The rows R of the linear channels are reordered (displacement only, both,
  velocity only) and stored transposed, so the displacement columns update only the first
  rows and the velocity columns only the last ones (zero blocks skipped). The bearing force
  of an output state is reused by the next step's first stage.
* **Trigonometry.** At constant speed the stage angles are θ + δ with δ fixed per block, so
  cos/sin are taken once per step and rotated by (cos, sin) δ (the difference to cos/sin of
  the rounded stage angle is the rounding of θ: 2e-11 relative after θ = 7e5 rad, ~1 h).
* **Bearing.** Ball angles from a table of cos/sin(2π j/N_b) and the angle-sum formula
  (no serial recurrence), and δ^1.5 = δ √δ when n = 3/2 (a correctly rounded square root
  instead of ``pow``).
* The kernel calls its right-hand side directly (not through a function argument), so it is
  ``cache=True``: no per-process compilation.

:func:`dr_benettin` does the same for ``benettin(dr_rhs, dr_jac, ...)`` (the largest Lyapunov
exponent of :meth:`DualRotor.lyapunov`): the tangent J v has the structure of f and goes
through the same fused product, instead of a dense (2r+3)² Jacobian and its product.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

#: padding of the vectorised dimensions (one AVX2 vector is 4 doubles, the loop body 8)
PAD = 8
#: entries of x after q' (1, four unbalance components, two bearing terms, one zero pad)
N_FORCE = 8

# slots of the scalar vector ``sc``
S_LAM, S_CAGE, S_UL, S_PL, S_UH, S_PH, S_CB, S_N, S_D0, S_NB, S_N15 = range(11)
N_SC = 11


def _pad(n: int, k: int) -> int:
    return -(-n // k) * k


@dataclass(frozen=True)
class KernelData:
    """Arrays of :func:`dr_block` (see the module docstring), built once per model."""

    sc: np.ndarray     # scalars (slots S_*)
    CT: np.ndarray     # (r, rp) Cᵀ
    GLT: np.ndarray    # (r, rp) G_Lᵀ
    GHT: np.ndarray    # (r, rp) G_Hᵀ
    M0: np.ndarray     # (2 rq + N_FORCE, rp) the stacked matrix Mᵀ with a zero D block
    Tm: np.ndarray     # (2, r) T = BᵀΦ
    ball: np.ndarray   # (2, N_b) cos, sin of the ball angles 2π j/N_b relative to the cage
    Rt: np.ndarray     # (2 rq, nlp) output rows, reordered, transposed
    i_q_end: int       # displacement columns update output slots [0, i_q_end)
    i_v_begin: int     # velocity columns update output slots [i_v_begin, nlp)
    perm: np.ndarray   # (n_lin,) output slot j is channel perm[j]


def build(r: int, lam: float, cage: float, U_LP: float, phi_LP: float, U_HP: float,
          phi_HP: float, Cb: float, n_exp: float, delta0: float, Nb: int,
          K: np.ndarray, C: np.ndarray, GL: np.ndarray, GH: np.ndarray, fg: np.ndarray,
          uLx: np.ndarray, uLy: np.ndarray, uHx: np.ndarray, uHy: np.ndarray, T: np.ndarray,
          R: np.ndarray) -> KernelData:
    """Kernel arrays from the reduced matrices (the arguments of :func:`.rhs.pack`)."""
    rp = _pad(r + 2, PAD)  # two spare columns: T q' (the rate of Δ)
    rq = _pad(r, 4)

    def tr(A):
        out = np.zeros((r, rp))
        out[:, :r] = A.T
        return out

    M0 = np.zeros((2 * rq + N_FORCE, rp))
    M0[:r, :r] = -K.T
    # rows 2rq: fg (x = 1), 2rq+1..2rq+4: unbalance, 2rq+5, 2rq+6: −T0, −T1, 2rq+7: zero
    M0[2 * rq:2 * rq + 7, :r] = np.vstack([fg, uLx, uLy, uHx, uHy, -T[0], -T[1]])
    M0[rq:rq + r, r] = T[0]      # a[r], a[r+1] = T q' = dΔ/dt
    M0[rq:rq + r, r + 1] = T[1]
    # outputs
    n = R.shape[0]
    has_q = np.any(R[:, :r] != 0.0, axis=1)
    has_v = np.any(R[:, r:] != 0.0, axis=1)
    group = np.where(has_q & ~has_v, 0, np.where(has_q & has_v, 1, 2))
    perm = np.lexsort((np.arange(n), group)).astype(np.int64)
    nlp = _pad(n, PAD)
    Rt = np.zeros((2 * rq, nlp))
    Rt[:r, :n] = R[perm, :r].T
    Rt[rq:rq + r, :n] = R[perm, r:].T
    n0 = int(np.sum(group == 0))
    n01 = int(np.sum(group <= 1))
    i_q_end = min(_pad(n01, PAD), nlp)
    i_v_begin = (n0 // PAD) * PAD
    sc = np.zeros(N_SC)
    sc[S_LAM], sc[S_CAGE] = lam, cage
    sc[S_UL], sc[S_PL], sc[S_UH], sc[S_PH] = U_LP, phi_LP, U_HP, phi_HP
    sc[S_CB], sc[S_N], sc[S_D0], sc[S_NB] = Cb, n_exp, delta0, Nb
    dth = 2.0 * math.pi / Nb
    ang = dth * np.arange(Nb)
    ball = np.ascontiguousarray(np.vstack([np.cos(ang), np.sin(ang)]))
    sc[S_N15] = 1.0 if n_exp == 1.5 else 0.0
    c = np.ascontiguousarray
    return KernelData(sc=sc, CT=tr(C), GLT=tr(GL), GHT=tr(GH), M0=M0, Tm=c(T, float), ball=ball,
                      Rt=Rt, i_q_end=i_q_end, i_v_begin=i_v_begin, perm=perm)


@njit(cache=True, inline="always")
def _hertz(dx, dyy, cth, sth, sc, ball):  # pragma: no cover
    """(F_x, F_y, balls in contact) of :func:`.bearing.hertz_force`; (cth, sth) = cos/sin θ_c.

    The ball angles θ_c + 2π j/N_b come from the angle-sum formula with the table ``ball``
    (cos, sin of 2π j/N_b) instead of the recurrence of ``hertz_force`` (same values to
    round-off, and independent per ball).
    """
    Cb = sc[S_CB]
    n_exp = sc[S_N]
    delta0 = sc[S_D0]
    n15 = sc[S_N15] != 0.0
    fx = 0.0
    fy = 0.0
    nc = 0
    bc = ball[0]
    bs = ball[1]
    for j in range(bc.shape[0]):
        c = cth * bc[j] - sth * bs[j]
        s = sth * bc[j] + cth * bs[j]
        d = dx * c + dyy * s - delta0
        if d > 0.0:
            if n15:
                f = Cb * (d * math.sqrt(d))
            else:
                f = Cb * d**n_exp
            fx += f * c
            fy += f * s
            nc += 1
    return fx, fy, nc


@njit(cache=True, inline="always")
def _delta(y, Tm, r):  # pragma: no cover
    """Δ = T q, the inter-shaft relative displacement."""
    dx = 0.0
    dyy = 0.0
    for i in range(r):
        dx += Tm[0, i] * y[i]
        dyy += Tm[1, i] * y[i]
    return dx, dyy


@njit(cache=True, inline="always")
def _rot(c, s, cd, sd):  # pragma: no cover
    """(cos, sin)(α + δ) from (cos, sin) α and (cos, sin) δ."""
    return c * cd - s * sd, s * cd + c * sd


@njit(cache=True, inline="always")
def _accumulate(M, x, a, q0, q1, i0):  # pragma: no cover
    """a[i] += Σ_{q0 ≤ q < q1} M[q, i0 + i] x[q] for i < len(a), four q at a time.

    ``a`` is a view starting at row i0 and every inner loop starts at 0 (numba then knows
    the index is non-negative and the loop vectorises); (q1 − q0) % 4 == 0.
    """
    n = a.shape[0]
    i1 = i0 + n
    for q in range(q0, q1, 4):
        x0 = x[q]
        x1 = x[q + 1]
        x2 = x[q + 2]
        x3 = x[q + 3]
        m0 = M[q, i0:i1]
        m1 = M[q + 1, i0:i1]
        m2 = M[q + 2, i0:i1]
        m3 = M[q + 3, i0:i1]
        for i in range(n):
            a[i] += (m0[i] * x0 + m1[i] * x1) + (m2[i] * x2 + m3[i] * x3)


@njit(cache=True, inline="always")
def _build_damping(M, CT, GLT, GHT, s, w2, r, rq):  # pragma: no cover
    """M[rq + k, i] = −(C + s G_L + ω₂ G_H)[i, k], i < r (the element formula of ``dr_rhs``)."""
    for k in range(r):
        Mk = M[rq + k]
        ck = CT[k]
        gl = GLT[k]
        gh = GHT[k]
        for i in range(r):
            Mk[i] = -(ck[i] + s * gl[i] + w2 * gh[i])


@njit(cache=True)
def _stage(z, s, acc, sc, M, a, k, r, rq, c1, s1, c2, s2, Fx, Fy):  # pragma: no cover
    """k = f(z) at speed s, angular acceleration acc, as :func:`.rhs.dr_rhs` (layout: dr_block).

    (c1, s1), (c2, s2) are cos/sin of θ₁ + φ_L and θ₂ + φ_H, (Fx, Fy) the bearing force at z;
    M's damping block is D(s). Writes the forcing entries of z (they are the tail of x) and
    leaves T q' in a[r], a[r + 1].
    """
    lam = sc[S_LAM]
    w2 = lam * s
    UL = sc[S_UL]
    UH = sc[S_UH]
    acch = lam * acc
    o = 2 * rq
    z[o] = 1.0
    z[o + 1] = UL * (s * s * c1 - acc * s1)
    z[o + 2] = UL * (s * s * s1 + acc * c1)
    z[o + 3] = UH * (w2 * w2 * c2 - acch * s2)
    z[o + 4] = UH * (w2 * w2 * s2 + acch * c2)
    z[o + 5] = Fx
    z[o + 6] = Fy
    # first tile initialises a (no zeroing pass), the others accumulate
    x0 = z[0]
    x1 = z[1]
    x2 = z[2]
    x3 = z[3]
    m0 = M[0]
    m1 = M[1]
    m2 = M[2]
    m3 = M[3]
    for i in range(a.shape[0]):
        a[i] = (m0[i] * x0 + m1[i] * x1) + (m2[i] * x2 + m3[i] * x3)
    _accumulate(M, z, a, 4, o + N_FORCE, 0)
    kv = k[rq:rq + r]
    zv = z[rq:rq + r]
    for i in range(r):
        k[i] = zv[i]
        kv[i] = a[i]
    ka = k[o + N_FORCE:]
    ka[0] = s
    ka[1] = w2
    ka[2] = sc[S_CAGE] * s


@njit(cache=True, inline="always")
def _output(z, s, sc, Rt, i_q_end, i_v_begin, perm, o, row, rq, Fx, Fy,
            nc):  # pragma: no cover
    """One output row, as :func:`.rhs.dr_out` ((Fx, Fy, nc): the bearing at z)."""
    nlp = Rt.shape[1]
    for i in range(nlp):
        o[i] = 0.0
    _accumulate(Rt, z, o[:i_q_end], 0, rq, 0)
    _accumulate(Rt, z, o[i_v_begin:], rq, 2 * rq, i_v_begin)
    nl = perm.shape[0]
    for j in range(nl):
        row[perm[j]] = o[j]
    row[nl] = Fx
    row[nl + 1] = Fy
    row[nl + 2] = nc
    ia = 2 * rq + N_FORCE
    row[nl + 3] = z[ia]
    row[nl + 4] = z[ia + 1]
    row[nl + 5] = z[ia + 2]
    row[nl + 6] = s
    row[nl + 7] = sc[S_LAM] * s


@njit(cache=True, inline="always")
def _trig(z, sc, ia):  # pragma: no cover
    """cos/sin of θ₁ + φ_L, θ₂ + φ_H and θ_c (z[ia], z[ia + 1], z[ia + 2])."""
    a1 = z[ia] + sc[S_PL]
    a2 = z[ia + 1] + sc[S_PH]
    tc = z[ia + 2]
    return (math.cos(a1), math.sin(a1), math.cos(a2), math.sin(a2), math.cos(tc),
            math.sin(tc))


@njit(cache=True)
def _speed(t: float, t0: float, T: float, s0: float, s1: float) -> float:  # pragma: no cover
    if T <= 0.0:
        return s1
    return s0 + (s1 - s0) * (t - t0) / T


@njit(cache=True, nogil=True)
def dr_block(y, t0, dt, n_samples, substeps, s0, s1, acc, sc, CT, GLT, GHT, M0, Tm, ball, Rt,
             i_q_end, i_v_begin, perm, Y, tY, bound, i_d, d_max, first_big):  # pragma: no cover
    """RK4 block of the reduced dual rotor with the contract of ``rk4_block``.

    Same steps and stage speeds as ``rk4_block(dr_rhs, dr_out, ...)``; ``y`` (2r+3) is updated
    in place, row i of ``Y`` receives the outputs at ``tY[i]`` = t0 + (i+1) dt (written here for
    every i, as ``t0 + dt * np.arange(1, n + 1)``). Returns the number of good
    samples (less than ``n_samples`` if a state became non-finite or left
    ``|y_k| <= bound``; nothing non-finite is written to ``Y``). ``first_big[0]`` receives the
    first row whose channels (i_d, i_d + 1) have a norm > ``d_max`` (−1: none).

    Inside, the state is held in the padded layout z = (q, 0…, q', 0…, x-tail, θ₁, θ₂, θ_c)
    whose head is the x of the fused product (no copies). Δ = T q is computed once per step;
    the stages use Δ + c h T q'_prev, T q' coming out of the product. At constant speed
    (s0 == s1) the stage angles are θ + δ with δ = h/2 ω or h ω fixed for the block, so cos/sin
    are taken once per step and rotated by the block's (cos, sin) δ; the bearing force and
    cos/sin θ_c of an output state are reused by the next step.
    """
    m = y.shape[0]
    r = (m - 3) // 2
    rq = (M0.shape[0] - N_FORCE) // 2
    ia = 2 * rq + N_FORCE
    nz = ia + 3
    lam = sc[S_LAM]
    cage = sc[S_CAGE]
    M = M0.copy()
    a = np.zeros(M0.shape[1])
    o = np.zeros(Rt.shape[1])
    z = np.zeros(nz)
    k1v = np.zeros(nz)
    k2v = np.zeros(nz)
    k3v = np.zeros(nz)
    k4v = np.zeros(nz)
    tmp = np.zeros(nz)
    for i in range(r):
        z[i] = y[i]
        z[rq + i] = y[r + i]
    for i in range(3):
        z[ia + i] = y[2 * r + i]
    h = dt / substeps
    T = dt * n_samples
    const = s0 == s1
    rh = np.empty(6)
    rf = np.empty(6)
    if const:
        w = (s1, lam * s1, cage * s1)
        for q in range(3):
            dh = 0.5 * h * w[q]
            df = h * w[q]
            rh[2 * q] = math.cos(dh)
            rh[2 * q + 1] = math.sin(dh)
            rf[2 * q] = math.cos(df)
            rf[2 * q + 1] = math.sin(df)
    for i in range(n_samples):
        tY[i] = t0 + dt * (i + 1)
    s_built = math.nan
    have_out = False
    first_big[0] = -1
    Fx = 0.0
    Fy = 0.0
    cc = 0.0
    sn = 0.0
    dx = 0.0
    dyy = 0.0
    for i in range(n_samples):
        for j in range(substeps):
            t = t0 + (i * substeps + j) * h
            sa = _speed(t, t0, T, s0, s1)
            sm = _speed(t + 0.5 * h, t0, T, s0, s1)
            se = _speed(t + h, t0, T, s0, s1)
            if sa != s_built:
                _build_damping(M, CT, GLT, GHT, sa, lam * sa, r, rq)
                s_built = sa
            # stage 1
            a1 = z[ia] + sc[S_PL]
            a2 = z[ia + 1] + sc[S_PH]
            c1 = math.cos(a1)
            s1_ = math.sin(a1)
            c2 = math.cos(a2)
            s2 = math.sin(a2)
            if not have_out:
                cc = math.cos(z[ia + 2])
                sn = math.sin(z[ia + 2])
                dx, dyy = _delta(z, Tm, r)
                Fx, Fy, _ = _hertz(dx, dyy, cc, sn, sc, ball)
            have_out = False
            _stage(z, sa, acc, sc, M, a, k1v, r, rq, c1, s1_, c2, s2, Fx, Fy)
            ex = a[r]
            ey = a[r + 1]
            for q in range(nz):
                tmp[q] = z[q] + 0.5 * h * k1v[q]
            if sm != s_built:
                _build_damping(M, CT, GLT, GHT, sm, lam * sm, r, rq)
                s_built = sm
            # stage 2
            if const:
                c1h, s1h = _rot(c1, s1_, rh[0], rh[1])
                c2h, s2h = _rot(c2, s2, rh[2], rh[3])
                cch, snh = _rot(cc, sn, rh[4], rh[5])
            else:
                c1h, s1h, c2h, s2h, cch, snh = _trig(tmp, sc, ia)
            Fx, Fy, _ = _hertz(dx + 0.5 * h * ex, dyy + 0.5 * h * ey, cch, snh, sc, ball)
            _stage(tmp, sm, acc, sc, M, a, k2v, r, rq, c1h, s1h, c2h, s2h, Fx, Fy)
            ex = a[r]
            ey = a[r + 1]
            for q in range(nz):
                tmp[q] = z[q] + 0.5 * h * k2v[q]
            # stage 3 (same angles as stage 2 at constant speed)
            if not const:
                c1h, s1h, c2h, s2h, cch, snh = _trig(tmp, sc, ia)
            Fx, Fy, _ = _hertz(dx + 0.5 * h * ex, dyy + 0.5 * h * ey, cch, snh, sc, ball)
            _stage(tmp, sm, acc, sc, M, a, k3v, r, rq, c1h, s1h, c2h, s2h, Fx, Fy)
            ex = a[r]
            ey = a[r + 1]
            for q in range(nz):
                tmp[q] = z[q] + h * k3v[q]
            if se != s_built:
                _build_damping(M, CT, GLT, GHT, se, lam * se, r, rq)
                s_built = se
            # stage 4
            if const:
                c1f, s1f = _rot(c1, s1_, rf[0], rf[1])
                c2f, s2f = _rot(c2, s2, rf[2], rf[3])
                ccf, snf = _rot(cc, sn, rf[4], rf[5])
            else:
                c1f, s1f, c2f, s2f, ccf, snf = _trig(tmp, sc, ia)
            Fx, Fy, _ = _hertz(dx + h * ex, dyy + h * ey, ccf, snf, sc, ball)
            _stage(tmp, se, acc, sc, M, a, k4v, r, rq, c1f, s1f, c2f, s2f, Fx, Fy)
            for q in range(nz):
                z[q] += h / 6.0 * (k1v[q] + 2.0 * k2v[q] + 2.0 * k3v[q] + k4v[q])
        bad = False
        for q in range(r):
            if (not np.isfinite(z[q]) or abs(z[q]) > bound or not np.isfinite(z[rq + q])
                    or abs(z[rq + q]) > bound):
                bad = True
        for q in range(3):
            if not np.isfinite(z[ia + q]) or abs(z[ia + q]) > bound:
                bad = True
        if bad:
            _unpack(z, y, r, rq, ia)
            return i
        te = t0 + (i + 1) * dt
        cc = math.cos(z[ia + 2])
        sn = math.sin(z[ia + 2])
        dx, dyy = _delta(z, Tm, r)
        Fx, Fy, nc = _hertz(dx, dyy, cc, sn, sc, ball)
        have_out = True
        row = Y[i]
        _output(z, _speed(te, t0, T, s0, s1), sc, Rt, i_q_end, i_v_begin, perm, o, row, rq,
                Fx, Fy, nc)
        if first_big[0] < 0 and math.hypot(row[i_d], row[i_d + 1]) > d_max:
            first_big[0] = i
    _unpack(z, y, r, rq, ia)
    return n_samples


@njit(cache=True, inline="always")
def _unpack(z, y, r, rq, ia):  # pragma: no cover
    for i in range(r):
        y[i] = z[i]
        y[r + i] = z[rq + i]
    for i in range(3):
        y[2 * r + i] = z[ia + i]


# ---------------------------------------------------------------------- tangent dynamics
@njit(cache=True, inline="always")
def _hertz_tangent(dx, dyy, cth, sth, sc, ball):  # pragma: no cover
    """Bearing force, its 2x2 derivative ∂F/∂Δ and ∂F/∂θ_c (:mod:`.bearing`, table angles).

    Returns (F_x, F_y, J_xx, J_xy, J_yy, G_x, G_y) as ``hertz_force_jac`` and
    ``hertz_force_dtheta`` (J is symmetric).
    """
    Cb = sc[S_CB]
    n_exp = sc[S_N]
    delta0 = sc[S_D0]
    fx = 0.0
    fy = 0.0
    jxx = 0.0
    jxy = 0.0
    jyy = 0.0
    gx = 0.0
    gy = 0.0
    bc = ball[0]
    bs = ball[1]
    for j in range(bc.shape[0]):
        c = cth * bc[j] - sth * bs[j]
        s = sth * bc[j] + cth * bs[j]
        d = dx * c + dyy * s - delta0
        if d > 0.0:
            dn1 = d**(n_exp - 1.0)
            f = Cb * dn1 * d
            fx += f * c
            fy += f * s
            kk = Cb * n_exp * dn1
            jxx += kk * c * c
            jxy += kk * c * s
            jyy += kk * s * s
            dd = -dx * s + dyy * c
            a = kk * dd
            gx += a * c - f * s
            gy += a * s + f * c
    return fx, fy, jxx, jxy, jyy, gx, gy


@njit(cache=True)
def _tangent_stages(z, zv, s, acc, sc, M, Tm, ball, a, k, kv, r, rq):  # pragma: no cover
    """k = f(z) and kv = J(z) zv (the Jacobian of :func:`.rhs.dr_jac` applied to zv).

    J zv has the structure of f: the same product M x with x = (v_q, v_q', 0, ∂f_L/∂θ₁ v_θ₁,
    ∂f_H/∂θ₂ v_θ₂, ∂F/∂Δ T v_q + ∂F/∂θ_c v_θc), and zero angle rates.
    """
    ia = 2 * rq + N_FORCE
    lam = sc[S_LAM]
    w2 = lam * s
    acch = lam * acc
    UL = sc[S_UL]
    UH = sc[S_UH]
    c1, s1, c2, s2, cc, sn = _trig(z, sc, ia)
    dx, dyy = _delta(z, Tm, r)
    Fx, Fy, jxx, jxy, jyy, gx, gy = _hertz_tangent(dx, dyy, cc, sn, sc, ball)
    _stage(z, s, acc, sc, M, a, k, r, rq, c1, s1, c2, s2, Fx, Fy)
    ux, uy = _delta(zv, Tm, r)
    vl = zv[ia]
    vh = zv[ia + 1]
    vc = zv[ia + 2]
    o = 2 * rq
    zv[o] = 0.0
    zv[o + 1] = UL * (-s * s * s1 - acc * c1) * vl
    zv[o + 2] = UL * (s * s * c1 - acc * s1) * vl
    zv[o + 3] = UH * (-w2 * w2 * s2 - acch * c2) * vh
    zv[o + 4] = UH * (w2 * w2 * c2 - acch * s2) * vh
    zv[o + 5] = jxx * ux + jxy * uy + gx * vc
    zv[o + 6] = jxy * ux + jyy * uy + gy * vc
    for i in range(a.shape[0]):
        a[i] = 0.0
    _accumulate(M, zv, a, 0, o + N_FORCE, 0)
    for i in range(r):
        kv[i] = zv[rq + i]
        kv[rq + i] = a[i]
    kv[ia] = 0.0
    kv[ia + 1] = 0.0
    kv[ia + 2] = 0.0


@njit(cache=True, inline="always")
def _norm2(v, r, rq, ia):  # pragma: no cover
    """Σ v_k² over the state entries of the padded layout (in the order q, q', angles)."""
    acc = 0.0
    for i in range(r):
        acc += v[i] * v[i]
    for i in range(r):
        acc += v[rq + i] * v[rq + i]
    for i in range(3):
        acc += v[ia + i] * v[ia + i]
    return acc


@njit(cache=True)
def dr_benettin(y, h, n_steps, renorm_every, s, v0, sc, CT, GLT, GHT, M0, Tm,
                ball):  # pragma: no cover
    """Largest Lyapunov exponent: ``benettin(dr_rhs, dr_jac, ...)`` of :mod:`rotor_twin.integrate.rk4`.

    RK4 on the state and one tangent vector at constant speed ``s`` (no angular
    acceleration), renormalised every ``renorm_every`` steps; returns ``(lambda, finite)``
    and advances ``y`` in place, as the shared integrator (same steps, sums reordered).
    """
    m = y.shape[0]
    r = (m - 3) // 2
    rq = (M0.shape[0] - N_FORCE) // 2
    ia = 2 * rq + N_FORCE
    nz = ia + 3
    M = M0.copy()
    _build_damping(M, CT, GLT, GHT, s, sc[S_LAM] * s, r, rq)
    a = np.zeros(M0.shape[1])
    z = np.zeros(nz)
    v = np.zeros(nz)
    ky = np.zeros((4, nz))
    kv = np.zeros((4, nz))
    ty = np.zeros(nz)
    tv = np.zeros(nz)
    for i in range(r):
        z[i] = y[i]
        z[rq + i] = y[r + i]
        v[i] = v0[i]
        v[rq + i] = v0[r + i]
    for i in range(3):
        z[ia + i] = y[2 * r + i]
        v[ia + i] = v0[2 * r + i]
    nv = math.sqrt(_norm2(v, r, rq, ia))
    for q in range(nz):
        v[q] /= nv
    acc = 0.0
    for i in range(n_steps):
        _tangent_stages(z, v, s, 0.0, sc, M, Tm, ball, a, ky[0], kv[0], r, rq)
        for q in range(nz):
            ty[q] = z[q] + 0.5 * h * ky[0, q]
            tv[q] = v[q] + 0.5 * h * kv[0, q]
        _tangent_stages(ty, tv, s, 0.0, sc, M, Tm, ball, a, ky[1], kv[1], r, rq)
        for q in range(nz):
            ty[q] = z[q] + 0.5 * h * ky[1, q]
            tv[q] = v[q] + 0.5 * h * kv[1, q]
        _tangent_stages(ty, tv, s, 0.0, sc, M, Tm, ball, a, ky[2], kv[2], r, rq)
        for q in range(nz):
            ty[q] = z[q] + h * ky[2, q]
            tv[q] = v[q] + h * kv[2, q]
        _tangent_stages(ty, tv, s, 0.0, sc, M, Tm, ball, a, ky[3], kv[3], r, rq)
        for q in range(nz):
            z[q] += h / 6.0 * (ky[0, q] + 2.0 * ky[1, q] + 2.0 * ky[2, q] + ky[3, q])
            v[q] += h / 6.0 * (kv[0, q] + 2.0 * kv[1, q] + 2.0 * kv[2, q] + kv[3, q])
        if (i + 1) % renorm_every == 0:
            nv = math.sqrt(_norm2(v, r, rq, ia))
            if not np.isfinite(nv) or nv == 0.0:
                _unpack(z, y, r, rq, ia)
                return 0.0, False
            acc += math.log(nv)
            for q in range(nz):
                v[q] /= nv
    nv = math.sqrt(_norm2(v, r, rq, ia))
    acc += math.log(nv)
    _unpack(z, y, r, rq, ia)
    return acc / (n_steps * h), True
