"""Convex MPC on a single-rigid-body model (after Di Carlo et al. 2018, MIT Cheetah 3).

State x = [Θ, p, ω, v] ∈ R¹² (roll-pitch-yaw, CoM position, world angular velocity, CoM velocity);
inputs u_k = ground reaction forces of the four feet (R¹²). With the yaw-only approximation

    Θ̇ = R_z(ψ)ᵀ ω,   ṗ = v,   ω̇ = I_w⁻¹ Σ r_i × f_i,   v̇ = Σ f_i / m − g,

discretised by forward Euler with step Δt over a horizon of N steps, the trajectory is affine in the
stacked forces, X = A_qp x₀ + B_qp U + D_qp, and the QP

    min_U (X − X_ref)ᵀ L (X − X_ref) + α‖U‖²   s.t. |f·t₁|, |f·t₂| ≤ μ f·n,  f_min ≤ f_z ≤ f_max

(a friction pyramid about the ground normal n under each foot, with tangents t₁, t₂) is solved with
proxsuite's dense solver. Forces of feet planned to swing are removed from the problem.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from quadrupedgpt.locomotion.qp import proxqp

GRAVITY = 9.81


def skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


@dataclass(frozen=True)
class MPCConfig:
    horizon: int = 10
    dt_s: float = 0.025
    mu: float = 0.6
    # a foot on ground steeper than mu allows plans with the friction the slope needs plus this margin,
    # mu_i = max(mu, tan(slope_i) + mu_slope_margin) (no ground can be walked with less), the slope
    # under each foot or the one ground normal's; None: mu everywhere
    mu_slope_margin: float | None = None
    f_min_n: float = 2.0
    f_max_n: float = 180.0
    # weights on [roll, pitch, yaw, x, y, z, wx, wy, wz, vx, vy, vz]
    q_weights: tuple[float, ...] = (60, 60, 10, 1, 1, 200, 0.5, 0.5, 1.0, 4, 4, 2)
    force_weight: float = 1e-5
    # proxsuite's iteration cap per solve (its default is 10 000): on 30 uneven-ground episodes 1000
    # changed nothing beyond rounding, 300 changed one episode. A QP that has not converged by then
    # keeps the last good forces (counted in ``ConvexMPC.failures``) rather than stalling the episode
    qp_max_iter: int = 1000


@dataclass
class SRBModel:
    """Mass (kg) and body-frame inertia (kg m²) of the single rigid body."""

    mass_kg: float
    inertia_body: np.ndarray = field(default_factory=lambda: np.diag([0.07, 0.26, 0.28]))


def friction_pyramid(normals: np.ndarray, mu: float | np.ndarray) -> np.ndarray:
    """(K, 4, 3) rows t₁ − μn, −t₁ − μn, t₂ − μn, −t₂ − μn (a force f is inside when rows @ f ≤ 0) for
    K unit normals (K, 3) and one μ or one per normal (K,); t₁ lies in the plane of the normal and the
    world x axis."""
    n = np.asarray(normals, dtype=float)
    t1 = np.cross(np.array([0.0, 1.0, 0.0]), n)
    t1 /= np.linalg.norm(t1, axis=-1, keepdims=True)
    t2 = np.cross(n, t1)
    m = np.asarray(mu, dtype=float)[..., None] * n
    return np.stack([t1 - m, -t1 - m, t2 - m, -t2 - m], axis=-2)


def slope_mu(normals: np.ndarray, mu: float, margin: float | None) -> np.ndarray:
    """The friction each foot plans with on ground of unit normal ``normals`` (K, 3): ``mu``, or on
    ground steeper than ``mu`` allows, ``tan(slope) + margin`` (see ``MPCConfig.mu_slope_margin``)."""
    n = np.asarray(normals, dtype=float)
    if margin is None:
        return np.full(n.shape[:-1], float(mu))
    tan = np.hypot(n[..., 0], n[..., 1]) / np.maximum(n[..., 2], 1e-6)
    return np.maximum(float(mu), tan + float(margin))


class ConvexMPC:
    """Solves the ground reaction forces for the current step. Stateless between calls except for
    cached constant matrices."""

    def __init__(self, model: SRBModel, config: MPCConfig = MPCConfig()):
        self.model = model
        self.cfg = config
        n = config.horizon
        self._Q = np.tile(np.asarray(config.q_weights, dtype=float), n)
        i_idx, j_idx = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
        self._lag = np.clip(i_idx - j_idx, 0, None)
        self._col = j_idx
        self._causal = (i_idx >= j_idx)[..., None, None].astype(float)
        self._normal: np.ndarray | None = None
        self.set_ground_normal(np.array([0.0, 0.0, 1.0]))
        self.last_forces = np.zeros((4, 3))
        self.next_forces = np.zeros((4, 3))
        self.failures = 0

    def set_ground_normal(self, normal: np.ndarray) -> None:
        """Align the friction pyramid with the ground normal (world frame): rows t₁ − μn, −t₁ − μn,
        t₂ − μn, −t₂ − μn (≤ 0) for one foot's force; f_z is boxed in [f_min, f_max]."""
        if self._normal is not None and np.allclose(normal, self._normal, atol=1e-4):
            return
        self._normal = np.array(normal, dtype=float)
        n = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
        self._mu = float(slope_mu(n[None], self.cfg.mu, self.cfg.mu_slope_margin)[0])
        self._fric = friction_pyramid(n[None], self._mu)[0]
        # block-diagonal rows for every (step, foot) pair of the horizon; a solve uses the top-left part
        self._C = np.kron(np.eye(4 * self.cfg.horizon), self._fric)

    def _dynamics(self, yaw: float, r_feet: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Discrete A (12x12) and per-step B (N, 12, 12) for foot positions ``r_feet`` (N, 4, 3)
        relative to the CoM."""
        dt, m = self.cfg.dt_s, self.model.mass_kg
        c, s = np.cos(yaw), np.sin(yaw)
        Rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
        A = np.eye(12)
        A[0:3, 6:9] = Rz.T * dt
        A[3:6, 9:12] = np.eye(3) * dt
        I_inv = np.linalg.inv(Rz @ self.model.inertia_body @ Rz.T)
        n = r_feet.shape[0]
        skews = np.zeros((n, 4, 3, 3))
        skews[..., 0, 1], skews[..., 0, 2] = -r_feet[..., 2], r_feet[..., 1]
        skews[..., 1, 0], skews[..., 1, 2] = r_feet[..., 2], -r_feet[..., 0]
        skews[..., 2, 0], skews[..., 2, 1] = -r_feet[..., 1], r_feet[..., 0]
        B = np.zeros((n, 12, 4, 3))
        B[:, 6:9] = np.einsum("ab,nfbc->nafc", I_inv * dt, skews)
        B[:, 9:12] = (np.eye(3) * (dt / m))[None, :, None, :]
        return A, B.reshape(n, 12, 12)

    def solve(self, x0: np.ndarray, x_ref: np.ndarray, r_feet: np.ndarray,
              contact: np.ndarray, normals: np.ndarray | None = None) -> np.ndarray:
        """Forces (4, 3) in the world frame to apply now.

        x0: (12,) current state; x_ref: (N, 12) reference for steps 1..N; r_feet: (N, 4, 3) foot
        positions relative to the CoM at each step (or (4, 3) held over the horizon); contact: (N, 4)
        planned stance of each foot at each step; normals: (N, 4, 3) or (4, 3) unit ground normals under
        each foot for its friction pyramid (None: the one normal of :meth:`set_ground_normal`).
        """
        cfg = self.cfg
        n = cfg.horizon
        contact = np.asarray(contact, dtype=bool)
        if not contact.any():
            self.last_forces = self.next_forces = np.zeros((4, 3))
            return self.last_forces
        r_feet = np.broadcast_to(r_feet, (n, 4, 3))
        A, Bs = self._dynamics(x0[2], r_feet)
        Apow = np.empty((n + 1, 12, 12))
        Apow[0] = np.eye(12)
        for k in range(1, n + 1):
            Apow[k] = A @ Apow[k - 1]
        d = np.zeros(12)
        d[11] = -GRAVITY * cfg.dt_s
        # X_{i+1} = A^(i+1) x0 + sum_{j<=i} A^(i-j) (B_j u_j + d),  i = 0..N-1
        free = np.einsum("kab,b->ka", Apow[1:], x0)
        drift = np.cumsum(np.einsum("kab,b->ka", Apow[:n], d), axis=0)
        G = np.matmul(Apow[:n, None], Bs[None])                      # G[k, j] = A^k B_j
        full = G[self._lag, self._col] * self._causal                 # (i, j, 12, 12): A^(i-j) B_j, j <= i
        cols = np.flatnonzero(contact.reshape(-1))          # active (step, foot) pairs
        steps, feet = np.divmod(cols, 4)
        nv = 3 * len(cols)
        # columns of the active forces: (i, 12 rows, j, 12 cols) -> pick (j, 3 foot columns)
        full = full.transpose(0, 2, 1, 3).reshape(12 * n, n, 4, 3)
        Bqp = full[:, steps, feet, :].reshape(12 * n, nv)
        err = (free + drift - x_ref).reshape(-1)
        BtL = Bqp.T * self._Q
        H = 2e3 * (BtL @ Bqp + cfg.force_weight * np.eye(nv))   # scaled by 1e3 for the solver
        g = 2e3 * BtL @ err
        if normals is None:
            C = self._C[: 4 * len(cols), : 3 * len(cols)]
            mu = np.full(len(cols), self._mu)
        else:
            ns = np.broadcast_to(normals, (n, 4, 3))[steps, feet]
            mu = slope_mu(ns, cfg.mu, cfg.mu_slope_margin)
            pyramids = friction_pyramid(ns, mu)
            C = np.zeros((4 * len(cols), nv))
            rows = np.arange(4 * len(cols)).reshape(-1, 4)
            C[rows[:, :, None], (3 * np.arange(len(cols)))[:, None, None] + np.arange(3)] = pyramids
        box = mu * cfg.f_max_n          # each force's tangential box: its own foot's mu
        lo = np.column_stack([-box, -box, np.full(len(cols), cfg.f_min_n)]).reshape(-1)
        hi = np.column_stack([box, box, np.full(len(cols), cfg.f_max_n)]).reshape(-1)
        qp = proxqp.dense.QP(nv, 0, C.shape[0], True)
        qp.settings.eps_abs = 1e-3
        qp.settings.max_iter = cfg.qp_max_iter
        qp.settings.verbose = False
        qp.init(H, g, None, None, C, np.full(C.shape[0], -1e4), np.zeros(C.shape[0]), lo, hi,
                compute_preconditioner=False)
        qp.solve()
        u = qp.results.x
        if qp.results.info.status != proxqp.QPSolverOutput.PROXQP_SOLVED or not np.all(np.isfinite(u)):
            # keep the last good forces for the feet that still stand rather than act on garbage
            self.failures += 1
            self.next_forces = self.last_forces * contact[min(1, n - 1)][:, None]
            return self.last_forces * contact[0][:, None]
        plan = np.zeros((2, 4, 3))
        for c, (j, i) in enumerate(zip(steps, feet)):
            if j < 2:
                plan[j, i] = u[3 * c:3 * c + 3]
        self.last_forces = plan[0]
        # forces planned for the next step, for feet that touch down before the next solve
        self.next_forces = plan[1]
        return plan[0]
