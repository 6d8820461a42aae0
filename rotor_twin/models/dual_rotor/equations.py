"""The physics of the reduced dual rotor, written once (Chen, Hou et al. 2024, Eq. (1)).

Everything here is compiled inline into the kernels of :mod:`.kernel` and, for the bearing,
into the static solution of :mod:`.linear`.

**Inter-shaft bearing** (Sects. 1, 2 and 4.4: a Hertz contact with a *fractional exponential
function*, the *radial clearance* δ₀ and the *variable stiffness excitation* of the balls
passing). The paper cites the model of its Ref. [47] (Villa, Sinou & Thouverez 2007) without
printing it; the standard form is used:

    δ_j = Δx cos θ_j + Δy sin θ_j − δ₀,    θ_j = θ_c + 2π (j−1)/N_b,
    F_x = C_b Σ_j H(δ_j) δ_j^n cos θ_j,     F_y = C_b Σ_j H(δ_j) δ_j^n sin θ_j,

with Δ = u_LP − u_HP the displacement of the inner race (on the LP shaft) relative to the outer
race (on the HP rotor). The balls push the inner race by −F and the outer race by +F. The cage
angle θ_c is a state; its speed is κ_c ω₁ (:attr:`.params.DualRotorParams.cage_ratio`).

**Reduced Eq. (1)** (modal reduction of :mod:`.reduction`). State y = (q (r), q' (r), θ₁, θ₂,
θ_c); the driven speed s is ω₁, ω₂ = λ s (Sect. 2), ω_c = κ_c s:

    q'' = Φᵀ f_g + Φᵀ f_u(θ₁, θ₂, s, s') − Tᵀ F(T q, θ_c) − K_r q − (C_r + s G_L + λ s G_H) q'

with T = BᵀΦ (2 × r) mapping q to Δ and the unbalance load U (s² cos(θ+φ) − s' sin(θ+φ),
s² sin(θ+φ) + s' cos(θ+φ)) at the disk.

**Layout of the compiled form** (arrays of :class:`.params.KernelData`). q'' = M x with
x = (q, q', 1, f_Lx, f_Ly, f_Hx, f_Hy, F_x, F_y) and M = [−K; −D; Φᵀf_g; u_Lx; u_Ly; u_Hx; u_Hy;
−T₀; −T₁] stored transposed (one contiguous row per entry of x, zero padded), with
D(s) = C + s G_L + ω₂ G_H. The state is held in the padded layout z = (q, 0…, q', 0…, x-tail,
θ₁, θ₂, θ_c) whose head is x itself. Two spare columns of M give T q' = dΔ/dt. The product is
accumulated four entries of x at a time over all r rows: the compiler vectorises the loop
without reassociating any sum (no ``fastmath``).

The ball angles θ_c + 2π j/N_b come from the angle-sum formula with a table of cos/sin 2π j/N_b
(independent per ball), and δ^1.5 = δ √δ when n = 3/2 (a correctly rounded square root instead
of ``pow``) in the force; the tangent uses δ^(n−1) δ.
"""
from __future__ import annotations

import math

from numba import njit

from rotor_twin.models.dual_rotor.params import (
    N_FORCE,
    S_CAGE,
    S_CB,
    S_D0,
    S_LAM,
    S_N,
    S_PH,
    S_PL,
    S_UH,
    S_UL,
)

__all__ = ["bearing_deflection", "build_damping", "hertz_force", "hertz_tangent",
           "output_row", "reduced_rhs", "reduced_tangent", "stage_trig", "unbalance_dtheta",
           "unbalance_force"]


# ---------------------------------------------------------------------- inter-shaft bearing
@njit(inline="always")
def bearing_deflection(y, Tm, r):  # pragma: no cover
    """Δ = T q = Bᵀ Φ q, the inter-shaft relative displacement u_LP − u_HP (x, y) [m]."""
    dx = 0.0
    dyy = 0.0
    for i in range(r):
        dx += Tm[0, i] * y[i]
        dyy += Tm[1, i] * y[i]
    return dx, dyy


@njit(inline="always")
def hertz_force(dx, dyy, cth, sth, Cb, n_exp, delta0, n15, ball):  # pragma: no cover
    """(F_x, F_y, balls in contact) of the Hertz bearing at Δ = (dx, dyy).

    ``(cth, sth)`` = cos/sin θ_c; ``ball`` (2, N_b) the cos/sin of the ball angles relative to
    the cage; ``n15``: n = 3/2 (δ^n as δ √δ).
    """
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


@njit(inline="always")
def hertz_tangent(dx, dyy, cth, sth, Cb, n_exp, delta0, ball):  # pragma: no cover
    """Bearing force, its derivative ∂F/∂Δ and ∂F/∂θ_c (tangent dynamics).

    Returns (F_x, F_y, J_xx, J_xy, J_yy, G_x, G_y): J = ∂F/∂Δ is symmetric, G = ∂F/∂θ_c. The
    force is C_b δ^(n−1) δ here (one power for force and stiffness).
    """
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


# ---------------------------------------------------------------------- unbalance
@njit(inline="always")
def unbalance_force(U, s, acc, c, sn):  # pragma: no cover
    """U (s² cos a − s' sin a, s² sin a + s' cos a), (c, sn) = cos/sin a, a = θ + φ [N]."""
    return U * (s * s * c - acc * sn), U * (s * s * sn + acc * c)


@njit(inline="always")
def unbalance_dtheta(U, s, acc, c, sn):  # pragma: no cover
    """∂/∂θ of :func:`unbalance_force` (the load rotated by +90°)."""
    return U * (-s * s * sn - acc * c), U * (s * s * c - acc * sn)


@njit(inline="always")
def stage_trig(z, sc, ia):  # pragma: no cover
    """cos/sin of θ₁ + φ_L, θ₂ + φ_H and θ_c (z[ia], z[ia + 1], z[ia + 2])."""
    a1 = z[ia] + sc[S_PL]
    a2 = z[ia + 1] + sc[S_PH]
    tc = z[ia + 2]
    return (math.cos(a1), math.sin(a1), math.cos(a2), math.sin(a2), math.cos(tc),
            math.sin(tc))


# ---------------------------------------------------------------------- reduced Eq. (1)
@njit(inline="always")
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


@njit(inline="always")
def build_damping(M, CT, GLT, GHT, s, w2, r, rq):  # pragma: no cover
    """M[rq + k, i] = −D(s)[i, k] = −(C + s G_L + ω₂ G_H)[i, k], i < r."""
    for k in range(r):
        Mk = M[rq + k]
        ck = CT[k]
        gl = GLT[k]
        gh = GHT[k]
        for i in range(r):
            Mk[i] = -(ck[i] + s * gl[i] + w2 * gh[i])


@njit(inline="always")
def reduced_rhs(z, s, acc, sc, M, a, k, r, rq, c1, s1, c2, s2, Fx, Fy):  # pragma: no cover
    """k = dz/dt of the reduced Eq. (1) at speed s and angular acceleration acc = s'.

    (c1, s1), (c2, s2) are cos/sin of θ₁ + φ_L and θ₂ + φ_H, (Fx, Fy) the bearing force at z
    (:func:`hertz_force`); M's damping block is D(s) (:func:`build_damping`). Writes the
    forcing entries of z (they are the tail of x) and leaves T q' in a[r], a[r + 1].
    """
    lam = sc[S_LAM]
    w2 = lam * s
    acch = lam * acc
    o = 2 * rq
    z[o] = 1.0
    z[o + 1], z[o + 2] = unbalance_force(sc[S_UL], s, acc, c1, s1)
    z[o + 3], z[o + 4] = unbalance_force(sc[S_UH], w2, acch, c2, s2)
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


@njit(inline="always")
def reduced_tangent(z, zv, s, acc, sc, M, Tm, ball, a, k, kv, r, rq):  # pragma: no cover
    """k = f(z) (:func:`reduced_rhs`) and kv = J(z) zv, J = ∂f/∂y the Jacobian.

    J zv has the structure of f: the same product M x with x = (v_q, v_q', 0, ∂f_L/∂θ₁ v_θ₁,
    ∂f_H/∂θ₂ v_θ₂, ∂F/∂Δ T v_q + ∂F/∂θ_c v_θc), and zero angle rates.
    """
    ia = 2 * rq + N_FORCE
    lam = sc[S_LAM]
    w2 = lam * s
    acch = lam * acc
    c1, s1, c2, s2, cc, sn = stage_trig(z, sc, ia)
    dx, dyy = bearing_deflection(z, Tm, r)
    Fx, Fy, jxx, jxy, jyy, gx, gy = hertz_tangent(dx, dyy, cc, sn, sc[S_CB], sc[S_N],
                                                  sc[S_D0], ball)
    reduced_rhs(z, s, acc, sc, M, a, k, r, rq, c1, s1, c2, s2, Fx, Fy)
    ux, uy = bearing_deflection(zv, Tm, r)
    vl = zv[ia]
    vh = zv[ia + 1]
    vc = zv[ia + 2]
    o = 2 * rq
    zv[o] = 0.0
    dlx, dly = unbalance_dtheta(sc[S_UL], s, acc, c1, s1)
    dhx, dhy = unbalance_dtheta(sc[S_UH], w2, acch, c2, s2)
    zv[o + 1] = dlx * vl
    zv[o + 2] = dly * vl
    zv[o + 3] = dhx * vh
    zv[o + 4] = dhy * vh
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


@njit(inline="always")
def output_row(z, s, sc, Rt, i_q_end, i_v_begin, perm, o, row, rq, Fx, Fy,
               nc):  # pragma: no cover
    """One output row: the linear channels R·(q, q'), then the bearing force (Fx, Fy, nc at
    z), the angles θ₁, θ₂, θ_c and the speeds ω₁, ω₂.

    The rows R are reordered (displacement only, both, velocity only) and stored transposed
    (``Rt``), so the displacement columns update only the first rows and the velocity columns
    only the last ones (zero blocks skipped).
    """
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
