"""Leg-inertial odometry: the linear Kalman filter of the MIT Cheetah software
(``PositionVelocityEstimator``), and foot contact from the foot-force sensors.

State (odometry frame, world-aligned): base position p, base velocity v, a world-frame accelerometer
bias b, foot positions f_1..f_4 (21 numbers). Per step of dt, with u = R a_imu + g (world):

    p ← p + v dt + (u − b) dt²/2,   v ← v + (u − b) dt,   b ← b + n_b,   f_i ← f_i + ρ_i dt
    f_i − p = R fk_i(q)                       for every foot                   (leg kinematics)
    v = −R (J_i q̇ + ω × r_i)                 for a foot in contact: its sole does not move

ρ_i is the known velocity of a standing foot's centre as its sphere rolls on the sole (ω_calf × r ẑ);
r_i, J_i are of the sole point.

A foot out of contact gets a huge process variance and no velocity measurement, so its state follows
the leg kinematics and does not pull the base. After touch-down a foot measures the base velocity from
``vel_settle_s`` and holds its position from ``pos_settle_s``. Vertically the position waits 0.07 s: a landing
foot's centre sinks and rises back by about a millimetre within its first tens of milliseconds (MuJoCo's
soft contact; a rubber foot pad does much the same), and a foot held from its landing on lowered the
base estimate at every step; meanwhile the accelerometer carries the height. The wait was measured on
the 2.5 ms physics (noise-free sensors, expert trot at 1 m/s, height error after 3 s): 0.03 s -7.1 cm,
0.06 s -1.6 cm, 0.07 s +0.5 cm (upward stairs +0.5 cm), 0.08 s +2.6 cm, 0.1 s +6.4 cm. Horizontally a
foot measures the velocity from 30 ms: a landing foot slides for a few steps after its impact, and from
10 ms its velocity threw the estimate 0.2-0.3 m/s off walking up the slope (expert preset, uphill
slope seeds 0, 1, 4, 5 on the perceived map: r_vxy 89.4 against 69.3 from 10 ms). The vertical velocity from the feet is weighted loosely (0.2 m/s): walking up
stairs on the estimate (before b was a state), 0.12 m/s let the estimated height sink (3 falls in 5)
and no vertical velocity from the feet let it rise (r_vxy 78); 0.2-0.3 m/s kept it within ~2 cm. No ground height is
ever measured: the height is relative to the start and drifts.

The vertical velocity is measured from touchdown (``vel_settle_s`` 0 vertically): over the whole
stance a foot's sink after its impact and its rise back cancel, where from 0.07 s on only the rise was
seen and read as the base sinking. In the example task's run (``quadrupedgpt run``, seed 0; its
gait lands harder than the expert trot: a foot's centre sinks ~2 cm, rises 2-4 mm after 0.07 s) the
estimated height replayed over the readings of the run on the true state drifted -0.40 m in 40 s with
0.07 s, -0.19 m from touchdown; the noise-free 2 s trot's largest height error 2.3 → 2.1 cm, the noisy
trot's 3.1 cm → under its test's 3 cm. The drift is not gone: the feet's soft contact still lowers the estimate.

Guards. Each standing foot's velocity and held position are chi-square gated (the three axes' squared
innovations over their predicted variances, ``gate_chi2``): a velocity that fails measures nothing
this step, a held position that fails is a slipped foot, re-anchored where its leg puts it. With no
foot in contact for over ``no_contact_s`` (tipping, fallen, lifted) a loose zero velocity
(``no_contact_vel_std_mps``) replaces the feet: the accelerometer alone ran away (a fallen Go2's
estimate drifted metres in seconds in that run, reading over 2 m/s while lying still).

b is MIT's filter's one addition here: it takes up the accelerometer's bias and, horizontally, the
gravity that a tilt error leaks in (walking up stairs on the estimate without it, the height estimate
rose 2-10 cm in 5 s and r_vxy fell to 82; with it 92.7 against 93.0 on the truth).

The model and C are the same for x, y and z and the noises are diagonal, so the 21-state filter splits
into three 7-state filters (p, v, b, f_1..f_4 along one axis): ``x`` is (N, 3, 7), ``P`` (N, 3, 7, 7);
exactly the 21-state filter with block-diagonal noise. Everything carries a leading batch axis N.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from quadrupedgpt.errors import ConfigError

_NX = 7                         # states of one axis: p, v, b, f_1..f_4
_F = slice(3, 7)                # the foot positions in one axis's state
# measurement matrix of one axis: rows f_i − p (4), then v from each foot (4)
_C = np.zeros((8, _NX))
_C[np.arange(4), 0] = -1.0
_C[np.arange(4), 3 + np.arange(4)] = 1.0
_C[4 + np.arange(4), 1] = 1.0
_DIAG = np.arange(_NX)
_EYE, _EYE8 = np.eye(_NX), np.eye(8)
_AXES = np.array([0, 0, 1])     # x and y take the horizontal value of a pair, z the vertical


@dataclass(frozen=True)
class OdometryConfig:
    """Noise and timing of the filter; pairs are (horizontal, vertical). Densities (per √Hz) become
    per-step variances with dt. The vertical acceleration is far better known than the horizontal: a
    tilt error θ leaks g sin θ into the horizontal axes but only g (1 − cos θ) into the vertical."""

    accel_noise: tuple[float, float] = (0.3, 0.05)      # m/s²/√Hz: accelerometer, attitude, lever arm
    accel_bias_walk: tuple[float, float] = (0.05, 0.01)   # m/s²/√s: random walk of the bias b
    accel_bias_std: tuple[float, float] = (0.1, 0.05)     # m/s²: its prior at reset
    pos_process_noise: float = 0.002                    # m/s/√Hz on p
    foot_slip_noise: tuple[float, float] = (0.003, 0.001)   # m/√s: a standing foot's slip
    swing_foot_noise: float = 10.0                      # m/√s: a foot in the air floats
    kin_pos_std_m: float = 0.005                        # leg kinematics (encoders, link lengths)
    # leg velocity (encoder rates, the 5 ms gyro lag); vertically looser, see the module docstring
    kin_vel_std_mps: tuple[float, float] = (0.12, 0.2)
    # after touch-down a foot measures the base velocity from vel_settle_s and holds its position
    # (low process noise) from pos_settle_s
    vel_settle_s: tuple[float, float] = (0.03, 0.0)
    pos_settle_s: tuple[float, float] = (0.02, 0.07)
    contact_on_n: float = 25.0      # foot force above which a foot comes into contact (N)
    contact_off_n: float = 15.0     # … and below which it leaves contact (hysteresis)
    # chi-square gate (3 degrees of freedom, x y z together) on each standing foot's innovations: a
    # foot whose velocity measurement fails it measures nothing this step; a held foot whose position
    # fails it has slipped and is re-anchored where its leg puts it (40: a 1e-8 tail; see the module docstring)
    gate_chi2: float = 40.0
    # no foot in contact for longer than no_contact_s (tipping, fallen, lifted): the accelerometer
    # alone would run away, so a loose zero-velocity pseudo-measurement keeps p and v bounded
    no_contact_s: float = 0.2
    no_contact_vel_std_mps: float = 0.5

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            values = v if isinstance(v, tuple) else (v,)
            if len(values) not in (1, 2) or not all(
                    isinstance(x, (int, float)) and np.isfinite(x) and x >= 0 for x in values):
                raise ConfigError(f"OdometryConfig.{f.name} must be a finite number >= 0 (or a pair of "
                                  f"them: horizontal, vertical), got {v!r}")
        if not 1.0 < self.contact_off_n <= self.contact_on_n:
            raise ConfigError("OdometryConfig needs 1 N < contact_off_n <= contact_on_n (a contact must "
                              f"read above RobotState's 1 N); got off {self.contact_off_n}, on {self.contact_on_n}")

    def per_axis(self, name: str) -> np.ndarray:
        """(3, 1) the x, y, z values of a field (a (horizontal, vertical) pair or one number)."""
        v = getattr(self, name)
        return np.asarray(v if isinstance(v, tuple) else (v, v), dtype=float)[_AXES][:, None]


def contact_hysteresis(force: np.ndarray, previous: np.ndarray, on_n: float, off_n: float) -> np.ndarray:
    """Foot contact (bool, same shape as ``force``): a foot comes into contact when its force exceeds
    ``on_n`` and stays in contact until it falls below ``off_n``."""
    return np.where(previous, force > off_n, force > on_n)


class LegOdometry:
    """The Kalman filter of the module docstring for N robots: ``x`` (N, 3, 7), per axis (x, y, z) the
    states p, v, b, f_1..f_4; ``P`` (N, 3, 7, 7)."""

    def __init__(self, config: OdometryConfig = OdometryConfig()):
        self.cfg = c = config
        self._q_v = c.per_axis("accel_noise") ** 2                        # (3, 1)
        self._q_b = c.per_axis("accel_bias_walk") ** 2
        self._p_b = c.per_axis("accel_bias_std") ** 2
        self._q_foot = c.per_axis("foot_slip_noise") ** 2
        self._r_vel = c.per_axis("kin_vel_std_mps") ** 2
        self._vel_settle = c.per_axis("vel_settle_s")
        self._pos_settle = c.per_axis("pos_settle_s")
        self._dt_s: float | None = None
        self.reset(np.zeros((1, 3)), np.zeros((1, 4, 3)))

    def reset(self, base_pos: np.ndarray, foot_rel: np.ndarray) -> None:
        """Start at rest at ``base_pos`` (N, 3), feet at base_pos + foot_rel (N, 4, 3), all standing."""
        n = base_pos.shape[0]
        self.x = np.zeros((n, 3, _NX))
        self.x[:, :, 0] = base_pos
        self.x[:, :, _F] = (base_pos[:, None] + foot_rel).transpose(0, 2, 1)
        self.P = np.zeros((n, 3, _NX, _NX))
        self.P[..., _DIAG, _DIAG] = [1e-8, 1e-4, 0.0] + [1e-6] * 4
        self.P[..., 2, 2] = self._p_b[:, 0]
        self.contact = np.ones((n, 4), dtype=bool)
        self.stance_s = np.full((n, 4), np.inf)
        self.no_contact_s = np.zeros(n)                 # time since any foot was last in contact
        self.gated = np.zeros((n, 4, 2), dtype=bool)    # last step: (velocity, position) gated per foot

    @property
    def base_pos(self) -> np.ndarray:
        return self.x[:, :, 0]

    @property
    def base_vel(self) -> np.ndarray:
        return self.x[:, :, 1]

    def contacts(self, foot_force: np.ndarray, dt_s: float) -> np.ndarray:
        """Update and return the contact state (N, 4) from the foot forces (N, 4)."""
        self.contact = contact_hysteresis(foot_force, self.contact, self.cfg.contact_on_n, self.cfg.contact_off_n)
        self.stance_s = np.where(self.contact, self.stance_s + dt_s, 0.0)
        self.no_contact_s = np.where(self.contact.any(axis=1), 0.0, self.no_contact_s + dt_s)
        return self.contact

    def _process(self, dt_s: float, n: int) -> np.ndarray:
        """(N, 3, 7) per-step process variances, those of the feet still to be filled in."""
        if dt_s != self._dt_s:
            self._q_pvb = np.concatenate([np.full((3, 1), self.cfg.pos_process_noise ** 2), self._q_v,
                                          self._q_b], 1) * dt_s
            self._dt_s = dt_s
        q = np.empty((n, 3, _NX))
        q[..., :3] = self._q_pvb
        return q

    def step(self, accel_world: np.ndarray, foot_rel: np.ndarray, base_vel_from_feet: np.ndarray,
             foot_roll_vel: np.ndarray, dt_s: float) -> None:
        """One predict and update. ``accel_world`` (N, 3): u; ``foot_rel`` (N, 4, 3): R fk_i(q);
        ``base_vel_from_feet`` (N, 4, 3): −R (J_i q̇ + ω × r_i) of each foot's sole point;
        ``foot_roll_vel`` (N, 4, 3): ρ_i."""
        cfg, x = self.cfg, self.x
        stance = np.where(self.contact, self.stance_s, -1.0)[:, None, :]              # (N, 1, 4)
        holding = stance >= self._pos_settle                                          # (N, 3, 4)
        measuring = stance >= self._vel_settle
        # predict: p += v dt + (u − b) dt²/2, v += (u − b) dt; b and the feet stay
        a = accel_world - x[:, :, 2]
        x[:, :, 0] += x[:, :, 1] * dt_s + 0.5 * dt_s ** 2 * a
        x[:, :, 1] += dt_s * a
        x[:, :, _F] += dt_s * foot_roll_vel.transpose(0, 2, 1) * holding
        q = self._process(dt_s, x.shape[0])
        q[..., _F] = np.where(holding, self._q_foot * dt_s, cfg.swing_foot_noise ** 2 * dt_s)
        P = self.P                  # A P Aᵀ, A = I + dt E_pv − dt E_vb (dropping the dt² term on p, b)
        P[..., 0, :] += dt_s * P[..., 1, :]
        P[..., 1, :] -= dt_s * P[..., 2, :]
        P[..., :, 0] += dt_s * P[..., :, 1]
        P[..., :, 1] -= dt_s * P[..., :, 2]
        P += q[..., None] * _EYE
        # update: measurement noise of the kinematic positions, then of the feet's velocities
        r = np.empty(x.shape[:2] + (8,))
        r[..., :4] = cfg.kin_pos_std_m ** 2
        r[..., 4:] = np.where(measuring, self._r_vel, 1e6)
        y = np.concatenate([foot_rel, base_vel_from_feet], axis=1).transpose(0, 2, 1)  # (N, 3, 8)
        # gate: each foot's 3-axis innovation against its predicted spread (the axes are independent)
        var = np.diagonal(_C @ P @ _C.T, axis1=-2, axis2=-1) + r                      # (N, 3, 8)
        chi2 = np.sum((y - x @ _C.T) ** 2 / var, axis=1)                              # (N, 8)
        bad_vel = measuring[:, 0] & (chi2[:, 4:] > cfg.gate_chi2)                    # (N, 4)
        slipped = holding.any(axis=1) & (chi2[:, :4] > cfg.gate_chi2)
        r[..., 4:] = np.where(bad_vel[:, None], 1e6, r[..., 4:])
        if slipped.any():           # re-anchor: the foot is where its leg puts it, as after a landing
            n_i, f_i = np.nonzero(slipped)
            x[n_i, :, 3 + f_i] = x[n_i, :, 0] + foot_rel[n_i, f_i]
            P[n_i, :, 3 + f_i, :] = 0.0
            P[n_i, :, :, 3 + f_i] = 0.0
            P[n_i, :, 3 + f_i, 3 + f_i] = cfg.swing_foot_noise ** 2 * dt_s
        self.gated = np.stack([bad_vel, slipped], axis=-1)
        # no foot in contact for a while: a loose zero velocity in the place of the first foot's
        airborne = self.no_contact_s > cfg.no_contact_s                              # (N,)
        y[..., 4] = np.where(airborne[:, None], 0.0, y[..., 4])
        r[..., 4] = np.where(airborne[:, None], cfg.no_contact_vel_std_mps ** 2, r[..., 4])
        CP = _C @ P                                                                   # (N, 3, 8, 7)
        S = CP @ _C.T
        S += r[..., None] * _EYE8
        K = np.linalg.solve(S, CP).swapaxes(-1, -2)                                   # (N, 3, 7, 8)
        x += (K @ (y - x @ _C.T)[..., None])[..., 0]
        P -= K @ CP
        self.P = 0.5 * (P + P.swapaxes(-1, -2))
