"""Dual-rotor-bearing-casing aero-engine model of Chen, Hou et al. (2024), reduced for real time.

Y. Chen, L. Hou, R. Lin, Y. Wang, N. A. Saeed, Y. Chen, "Combination resonances of a
dual-rotor-bearing-casing system", Nonlinear Dynamics (2024). Eq. (1) M X'' + C X' + K X =
F(X, t) on 71 nodes × 4 DOF = 284 DOF (Sect. 2), F = LP and HP unbalance + the Hertz force of
the inter-shaft bearing. The structure is the reconstruction of :mod:`.layout` (the paper
prints no dimensions); the time model is the modal reduction of :mod:`.reduction`, its
physics in :mod:`.equations` and its compiled integrators in :mod:`.kernel`. The full 284-DOF
matrices stay available (``assembly``, ``K_lin``) for the linear studies of :mod:`.studies`
(Campbell diagram, critical speeds, unbalance response); the full model has no time
integrator here.
"""
from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np

from rotor_twin.models.base import Block, Channel, DivergenceError, DrivetrainModel, Shaft
from rotor_twin.models.dual_rotor import layout as L
from rotor_twin.models.dual_rotor.equations import hertz_force
from rotor_twin.models.dual_rotor.fe import DOF_PER_NODE, Assembly
from rotor_twin.models.dual_rotor.kernel import dr_benettin, dr_block
from rotor_twin.models.dual_rotor.linear import (
    CAMPBELL_GRID,
    StaticEquilibrium,
    bearing_map,
    campbell_reduced,
    critical_speed_crossings,
    gravity_load,
    reference_stiffness,
    static_equilibrium,
)
from rotor_twin.models.dual_rotor.params import (
    S_N15,
    DualRotorParams,
    KernelData,
    kernel_data,
    pack,
)
from rotor_twin.models.dual_rotor.reduction import ReducedBasis, reduce


class DualRotor(DrivetrainModel):
    """Chen, Hou et al. (2024) dual-rotor-bearing-casing system, Eq. (1), modally reduced."""

    name = "dual_rotor"
    paper = ("Y. Chen, L. Hou, R. Lin, Y. Wang, N. A. Saeed, Y. Chen, Combination resonances of "
             "a dual-rotor-bearing-casing system, Nonlinear Dynamics (2024)")
    params_type = DualRotorParams
    speed_parameter = "omega1"
    speed_unit = "rad/s"
    strobe_channels: ClassVar[tuple[str, ...]] = ("x_LPT", "y_LPT")
    """The LPT disk (node 19), the paper's response node (Sect. 4.2)."""

    def __init__(self, params: DualRotorParams | None = None) -> None:
        super().__init__(params if params is not None else DualRotorParams())
        self.params: DualRotorParams
        P = self.params
        P.validate()
        self.assembly: Assembly = L.build_assembly(P)
        asm = self.assembly
        self.B = bearing_map(asm, L.IS_LP_NODE - 1, L.IS_HP_NODE - 1)
        self.f_g = gravity_load(asm, P.g)
        self.static: StaticEquilibrium = static_equilibrium(
            asm, self.B, self.f_g, P.Cb, P.n_exp, P.delta0, P.Nb)
        self.k_ref = reference_stiffness(P.W_ref, P.Cb, P.n_exp, P.delta0, P.Nb)
        self.K_b_lin = self.k_ref * np.eye(2)
        self.K_lin = asm.K + self.B @ self.K_b_lin @ self.B.T
        self.e_LPx = self._unit(L.NODE_LPT, 0)
        self.e_LPy = self._unit(L.NODE_LPT, 1)
        self.e_HPx = self._unit(L.HP_DISK_NODES[6], 0)
        self.e_HPy = self._unit(L.HP_DISK_NODES[6], 1)
        loads = np.column_stack([self.B, self.f_g, self.e_LPx, self.e_LPy, self.e_HPx,
                                 self.e_HPy])
        self.basis: ReducedBasis = reduce(asm.M, asm.K, asm.C, asm.G_L, asm.G_H, self.K_lin,
                                          P.n_modes, loads)
        self.cage_ratio = P.cage_ratio
        self._channels, rows = self._build_channels()
        Phi = self.basis.Phi
        r = Phi.shape[1]
        self.r = r
        Z = np.zeros_like(Phi)
        self._R_phys = rows                       # (n_lin, 2n) physical rows
        R = rows @ np.block([[Phi, Z], [Z, Phi]])  # (n_lin, 2r)
        T = self.B.T @ Phi
        self.T: np.ndarray = T
        """(2, r) T = BᵀΦ: the inter-shaft relative displacement Δ = T q."""
        b = self.basis
        self._p = pack(r, P.Nb, P.Cb, P.n_exp, P.delta0, P.lam, self.cage_ratio, P.U_LP,
                       P.phi_LP, P.U_HP, P.phi_HP, b.K, b.C, b.G_L, b.G_H, Phi.T @ self.f_g,
                       Phi.T @ self.e_LPx, Phi.T @ self.e_LPy, Phi.T @ self.e_HPx,
                       Phi.T @ self.e_HPy, T, R)
        self._n_lin = R.shape[0]
        self._i_dx = self.channel_index("dx_IS")
        self._h = self.step_size()
        self._kd: KernelData = kernel_data(
            r, P.lam, self.cage_ratio, P.U_LP, P.phi_LP, P.U_HP, P.phi_HP, P.Cb, P.n_exp,
            P.delta0, P.Nb, b.K, b.C, b.G_L, b.G_H, Phi.T @ self.f_g,
            Phi.T @ self.e_LPx, Phi.T @ self.e_LPy, Phi.T @ self.e_HPx, Phi.T @ self.e_HPy, T, R)

    # ------------------------------------------------------------------ helpers
    def _unit(self, node: int, w: int) -> np.ndarray:
        e = np.zeros(self.assembly.n)
        e[DOF_PER_NODE * (node - 1) + w] = 1.0
        return e

    def _build_channels(self) -> tuple[tuple[Channel, ...], np.ndarray]:
        n = self.assembly.n
        chans: list[Channel] = []
        rows: list[np.ndarray] = []

        def add(name, unit, qty, dof, desc, row):
            chans.append(Channel(name, unit, qty, dof, desc))
            rows.append(row)

        def pos(node, w, vel=False):
            row = np.zeros(2 * n)
            row[(n if vel else 0) + DOF_PER_NODE * (node - 1) + w] = 1.0
            return row

        P = self.params
        for i, (sname, a, b) in enumerate(L.SUPPORTS):
            k = getattr(P, f"k{i + 1}")
            c = getattr(P, f"c{i + 1}")
            for w, ax in ((0, "x"), (1, "y")):
                add(f"{ax}_{sname}", "m", "position", f"{sname}_{ax}",
                    f"{ax} displacement of node {a} at support {sname}", pos(a, w))
            for w, ax in ((0, "x"), (1, "y")):
                add(f"v{ax}_{sname}", "m/s", "velocity", f"{sname}_{ax}",
                    f"{ax} velocity of node {a} at support {sname}", pos(a, w, True))
            for w, ax in ((0, "x"), (1, "y")):
                row = -k * pos(a, w) - c * pos(a, w, True)
                if b > 0:
                    row += k * pos(b, w) + c * pos(b, w, True)
                tgt = f"node {b}" if b > 0 else "ground"
                add(f"F{ax}_{sname}", "N", "effort", f"{sname}_{ax}",
                    f"force of support {sname} (k{i + 1}, c{i + 1}, to {tgt}) on node {a}, {ax}",
                    row)
        a, h = L.IS_LP_NODE, L.IS_HP_NODE
        for w, ax in ((0, "x"), (1, "y")):
            add(f"{ax}_IS_LP", "m", "other", "", f"{ax} of the LP node {a} (inner race)", pos(a, w))
        for w, ax in ((0, "x"), (1, "y")):
            add(f"{ax}_IS_HP", "m", "other", "", f"{ax} of the HP node {h} (outer race)", pos(h, w))
        for w, ax in ((0, "x"), (1, "y")):
            add(f"d{ax}_IS", "m", "position", f"IS_{ax}",
                f"inter-shaft relative displacement u_LP − u_HP, {ax}", pos(a, w) - pos(h, w))
        for w, ax in ((0, "x"), (1, "y")):
            add(f"vd{ax}_IS", "m/s", "velocity", f"IS_{ax}",
                f"inter-shaft relative velocity, {ax}", pos(a, w, True) - pos(h, w, True))
        for w, ax in ((0, "x"), (1, "y")):
            add(f"{ax}_LPT", "m", "position", f"LPT_{ax}",
                f"{ax} displacement of the LPT disk, node {L.NODE_LPT} (paper's response node)",
                pos(L.NODE_LPT, w))
        for w, ax in ((0, "x"), (1, "y")):
            add(f"v{ax}_LPT", "m/s", "velocity", f"LPT_{ax}", f"{ax} velocity of the LPT disk",
                pos(L.NODE_LPT, w, True))
        chans += [
            Channel("Fx_IS", "N", "effort", "IS_x",
                    "Hertz force of the balls on the HP outer race, x (−F on the LP shaft)"),
            Channel("Fy_IS", "N", "effort", "IS_y", "Hertz force on the HP outer race, y"),
            Channel("nc_IS", "1", "other", "", "number of balls in contact"),
            Channel("theta_LP", "rad", "angle", "LP", "LP shaft angle θ₁ (unwrapped)"),
            Channel("theta_HP", "rad", "angle", "HP", "HP shaft angle θ₂ (unwrapped)"),
            Channel("theta_cage", "rad", "other", "", "cage angle θ_c (unwrapped)"),
            Channel("Omega_LP", "rad/s", "speed", "LP", "LP speed ω₁"),
            Channel("Omega_HP", "rad/s", "speed", "HP", "HP speed ω₂ = λ ω₁"),
        ]
        return tuple(chans), np.array(rows)

    # ------------------------------------------------------------------ contract
    @property
    def channels(self) -> tuple[Channel, ...]:
        """Supports S1–S9 (x, y, vx, vy, Fx, Fy), inter-shaft bearing, LPT disk, angles, speeds."""
        return self._channels

    @property
    def shafts(self) -> tuple[Shaft, ...]:
        """Two keyphasors: the LP rotor (ω₁) and the HP rotor (ω₂)."""
        return (Shaft("LP", "theta_LP", "Omega_LP"), Shaft("HP", "theta_HP", "Omega_HP"))

    @property
    def n_state(self) -> int:
        """State size 2r + 3 (modal coordinates, rates, θ₁, θ₂, θ_c)."""
        return 2 * self.r + 3

    def step_size(self) -> float:
        """Largest RK4 step [s]: 1.5/ω_max of the Ritz frequencies (RK4 limit 2.78/ω_max).

        The contact stiffens with load (∝ δ^½), so the linearised ω_max is given a margin of
        ~1.9; ``h_max`` > 0 overrides it (check it with the step-halving test).
        """
        if self.params.h_max > 0:
            return self.params.h_max
        return 1.5 / float(self.basis.omega.max())

    def substeps(self, dt: float) -> int:
        """RK4 substeps per output interval ``dt`` (from :meth:`step_size`)."""
        return max(1, int(math.ceil(dt / self._h - 1e-9)))

    def packed(self) -> np.ndarray:
        """A copy of the flat parameter vector (:func:`.params.pack`: header slots ``H_*``, then
        the reduced matrices); the compiled kernels read the same numbers laid out for speed
        (:class:`.params.KernelData`)."""
        return self._p.copy()

    def equilibrium(self, speed: float | None = None) -> np.ndarray:
        """Static equilibrium under gravity (cage-averaged contact), at rest, angles 0.

        The static loads do not depend on the speed, so neither does the state (``speed`` is
        accepted for the interface); with g = 0 it is the zero state.
        """
        y = np.zeros(self.n_state)
        Phi = self.basis.Phi
        y[:self.r] = Phi.T @ (self.assembly.M @ self.static.u)
        return y

    def initial_state(self) -> np.ndarray:
        """The static equilibrium (:meth:`equilibrium`)."""
        return self.equilibrium()

    def strobe_period(self, speed: float) -> float:
        """One LP revolution 2π/|ω₁| [s] (the driven shaft).

        At λ = 1.2 with the paper's cage the response repeats after 10 LP revolutions (every
        line is a multiple of ω₁/10): a periodic orbit shows as 10 points per period.
        """
        return super().strobe_period(speed)

    def to_physical(self, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(u, u') of the 284 DOFs from a reduced state (or states, shape (2r+3, k))."""
        Phi = self.basis.Phi
        return Phi @ state[:self.r], Phi @ state[self.r:2 * self.r]

    def advance(self, state: np.ndarray, t0: float, n_samples: int, dt: float,
                speed0: float, speed1: float) -> Block:
        """Integrate one block with the model's compiled RK4 (:meth:`substeps` steps per sample).

        :func:`.kernel.dr_block` takes the same RK4 steps as the shared ``rk4_block`` and
        reproduces it on an element-wise right-hand side to round-off, ~4x faster (fused
        vectorised matrix products, see :mod:`.kernel`). The angular acceleration
        s' = (speed1 − speed0)/(n dt) of the block enters the tangential unbalance term. Raises
        :class:`DivergenceError` on non-finite states or when |Δ| of the inter-shaft bearing
        exceeds ``x_max``.
        """
        if state.shape != (self.n_state,):
            raise ValueError(f"state: must have shape ({self.n_state},) (got {state.shape})")
        if n_samples < 1 or not dt > 0:
            raise ValueError(f"n_samples, dt: must be >= 1 and > 0 (got {n_samples}, {dt})")
        acc = (speed1 - speed0) / (n_samples * dt)
        Y = np.empty((n_samples, len(self._channels)))
        y = np.ascontiguousarray(state, dtype=np.float64)
        k = self._kd
        big = np.empty(1, dtype=np.int64)
        t = np.empty(n_samples)
        good = dr_block(y, float(t0), float(dt), int(n_samples), self.substeps(dt), float(speed0),
                        float(speed1), float(acc), k.sc, k.CT, k.GLT, k.GHT, k.M0, k.Tm,
                        k.ball, k.Rt, k.i_q_end, k.i_v_begin, k.perm, Y, t, 1e6, self._i_dx,
                        self.params.x_max, big)
        if good < n_samples:
            raise DivergenceError(self.name, float(t[good]), "non-finite state")
        if big[0] >= 0:
            raise DivergenceError(
                self.name, float(t[big[0]]),
                f"|Δ| of the inter-shaft bearing > x_max = {self.params.x_max:g} m")
        if y is not state:
            state[:] = y
        return Block(t=t, y=Y)

    def base_frequencies(self, speed: float | None = None) -> dict[str, float]:
        """f_LP = ω₁/2π, f_HP = λ f_LP, f_cage = κ_c f_LP, f_VC = N_b f_cage [Hz].

        f_VC is the ball-passing (varying compliance) frequency in the fixed frame; with the
        paper's cage (ω₁+ω₂)/2 every line is a multiple of f_LP/10 at λ = 1.2.
        """
        s = self.nominal_speed if speed is None else speed
        f1 = s / (2 * math.pi)
        fc = self.cage_ratio * f1
        return {"f_LP": f1, "f_HP": self.params.lam * f1, "f_cage": fc,
                "f_VC": self.params.Nb * fc}

    def natural_frequencies(self) -> dict[str, float]:
        """Linear critical speeds [Hz, of ω₁] and the forward modes at the nominal ω₁ [Hz].

        ``crit_HP_1`` is the first ω₁/2π at which ω₂ crosses a forward mode (the paper's P1),
        ``crit_LP_1`` the first LP crossing (P2); ``f_fw_i`` the forward whirl frequencies
        (reduced Campbell diagram, :func:`.studies.critical_speeds`).
        """
        lam = self.params.lam
        Kr, rxy = self.linear_reduced()
        cs = critical_speed_crossings(
            CAMPBELL_GRID, campbell_reduced(self.basis, Kr, lam, CAMPBELL_GRID, rxy, 18), lam, 6)
        out: dict[str, float] = {}
        if cs.HP.size:
            out["crit_HP_1"] = float(cs.HP[0] / (2 * math.pi))
        if cs.LP.size:
            out["crit_LP_1"] = float(cs.LP[0] / (2 * math.pi))
        wm = campbell_reduced(self.basis, Kr, lam, np.array([self.nominal_speed]), rxy, 12)[0]
        for i, f in enumerate(wm.freq[wm.forward > 0.5][:4]):
            out[f"f_fw_{i + 1}"] = float(f / (2 * math.pi))
        return out

    def linear_reduced(self) -> tuple[np.ndarray, np.ndarray]:
        """(K_r + TᵀK̄_bT, Φ rows of the rotor nodes' (x, y)): the reduced linearised stiffness
        (bearing at ``W_ref``) and the projection that tells forward from backward whirl."""
        Kr = self.basis.K + self.T.T @ self.K_b_lin @ self.T
        rxy = L.rotor_xy_dofs()
        return Kr, np.stack([self.basis.Phi[rxy[:, 0]], self.basis.Phi[rxy[:, 1]]], 0)

    def lyapunov(self, state: np.ndarray, t0: float, duration: float, speed: float) -> float:
        """Largest Lyapunov exponent [1/s] of the reduced model (Benettin, analytic Jacobian).

        State and one tangent vector are integrated with RK4 at :meth:`step_size`,
        renormalised every 50 steps (:func:`.kernel.dr_benettin`: the shared ``benettin`` with
        ``dr_rhs``/``dr_jac``, reproduced to round-off, cached and ~7x faster). The tangent
        vector has zero angle components (the three phase directions are neutral and would
        bias the estimate towards 0). On the periodic and quasi-periodic responses of this
        lightly damped system the exponent is slightly negative (≈ −ζω of the least damped
        mode); choose ``duration`` ≥ 1 s. ``state`` is advanced.
        """
        if not duration > 0:
            raise ValueError(f"duration: must be > 0 (got {duration})")
        h = self.step_size()
        n = max(50, int(math.ceil(duration / h)))
        h = duration / n
        y = np.ascontiguousarray(state, dtype=np.float64)
        v0 = np.zeros(self.n_state)
        v0[:2 * self.r] = 1.0
        k = self._kd
        lam, ok = dr_benettin(y, h, n, 50, float(speed), v0, k.sc, k.CT, k.GLT, k.GHT, k.M0,
                              k.Tm, k.ball)
        if not ok or not np.all(np.isfinite(y)):
            raise DivergenceError(self.name, t0 + duration, "tangent dynamics diverged")
        if y is not state:
            state[:] = y
        return float(lam)

    # ------------------------------------------------------------------ baseline
    def rhs_numpy(self, t: float, y: np.ndarray, speed: float | None = None) -> np.ndarray:
        """dy/dt of the reduced Eq. (1) with numpy matrix products, at constant speed.

        The baseline of the benchmarks (``scipy.integrate.solve_ivp`` on a numpy right-hand
        side); the bearing force is :func:`.equations.hertz_force`.
        """
        P = self.params
        s = self.nominal_speed if speed is None else speed
        b = self.basis
        r = self.r
        y = np.asarray(y, dtype=float)
        q, qd = y[:r], y[r:2 * r]
        th1, th2, thc = y[2 * r], y[2 * r + 1], y[2 * r + 2]
        d = self.T @ q
        sc = self._kd.sc
        Fx, Fy, _ = hertz_force(float(d[0]), float(d[1]), math.cos(thc), math.sin(thc), P.Cb,
                                P.n_exp, P.delta0, bool(sc[S_N15] != 0.0), self._kd.ball)
        w2 = P.lam * s
        Phi = b.Phi
        f = Phi.T @ self.f_g
        f = f + P.U_LP * s**2 * (Phi.T @ self.e_LPx * math.cos(th1 + P.phi_LP)
                                 + Phi.T @ self.e_LPy * math.sin(th1 + P.phi_LP))
        f = f + P.U_HP * w2**2 * (Phi.T @ self.e_HPx * math.cos(th2 + P.phi_HP)
                                  + Phi.T @ self.e_HPy * math.sin(th2 + P.phi_HP))
        qdd = f - self.T.T @ np.array([Fx, Fy]) - b.K @ q - (b.C + s * b.G_L + w2 * b.G_H) @ qd
        return np.concatenate([qd, qdd, [s, w2, self.cage_ratio * s]])

    def describe(self) -> dict[str, Any]:
        """Contract description plus the reduction size."""
        d = super().describe()
        d["reduced_dofs"] = self.r
        d["full_dofs"] = self.assembly.n
        return d

