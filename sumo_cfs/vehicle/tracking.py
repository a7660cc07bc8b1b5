"""Low-level tracking of a planned trajectory ("Low-level Controller" paragraph of the paper).

A plan is an array ``(H, 2)`` of positions [m] sampled every ``T_s`` [s], its first point at
time ``plan_t0`` [s].  Between samples the plan is linear in time; before the first and after
the last sample it is extrapolated with the first / last segment's velocity.

Units throughout: metres, seconds, radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sumo_cfs.vehicle.model import VehicleState

__all__ = ["TrackingLimits", "TrackingController", "ideal_tracking"]

_EPS_LEN = 1e-9  # [m] segments shorter than this carry no direction (vehicle standing)
_EPS_SPEED = 1e-6  # [m/s] below this the plan's velocity has no usable direction
# [m/s] a plan creeping backwards slower than this keeps the heading (a car does not turn round
# on the spot: micro-steps of 1e-6 m at a stop line turned queued vehicles by 180 deg)
CREEP_SPEED = 0.1


@dataclass(frozen=True)
class TrackingLimits:
    """Actuator saturation of the paper: a in [a_min, a_max] [m/s^2], |delta| <= delta_max [rad]."""

    a_min: float = -5.0
    a_max: float = 5.0
    delta_max: float = math.radians(45.0)


def _as_plan(plan: ArrayLike) -> NDArray[np.float64]:
    p = np.asarray(plan, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2 or p.shape[0] < 2:
        raise ValueError(f"plan must have shape (H, 2) with H >= 2, got {p.shape}")
    return p


def _wrap(angle: float) -> float:
    return math.remainder(angle, 2.0 * math.pi)


def _segment_and_fraction(tau: float, H: int) -> tuple[int, float]:
    """Segment index k in [0, H-2] and fraction u (unbounded outside the plan) for time index tau."""
    k = min(max(math.floor(tau), 0), H - 2)
    return k, tau - k


def _vertex_kinematics(p: NDArray[np.float64], T_s: float):
    """Per-sample velocity vectors (central differences, one-sided at the ends) and speeds.

    Vertex speed is the mean of the adjacent segment speeds (one segment at the ends), so a
    stop in the plan gives exactly zero and a constant-speed curve gives exactly that speed.
    """
    vel = np.gradient(p, T_s, axis=0, edge_order=1)
    seg_speed = np.linalg.norm(np.diff(p, axis=0), axis=1) / T_s
    speed = np.empty(p.shape[0])
    speed[0], speed[-1] = seg_speed[0], seg_speed[-1]
    speed[1:-1] = 0.5 * (seg_speed[:-1] + seg_speed[1:])
    return vel, speed


def ideal_tracking(
    plan: ArrayLike, plan_t0: float, t_next: float, T_s: float, prev_theta: float = 0.0,
    creep_speed: float = CREEP_SPEED,
) -> VehicleState:
    """The paper's "ideal tracking": the vehicle is exactly on the plan at time ``t_next``.

    Position is the plan linearly interpolated at the fractional time ``(t_next - plan_t0)/T_s``
    (extrapolated with the first/last segment velocity outside the plan).  Velocity at the
    samples is the central difference (one-sided at the ends), linearly interpolated in time
    and held constant outside the plan; heading is its direction (``prev_theta`` is kept when
    the plan's velocity is ~0, e.g. a standing vehicle, or moves against ``prev_theta`` slower than
    ``creep_speed`` [m/s]; ``inf``: a car reversing, which never turns round) and speed is the
    interpolated sample speed (see ``_vertex_kinematics``).
    """
    p = _as_plan(plan)
    H = p.shape[0]
    k, u = _segment_and_fraction((t_next - plan_t0) / T_s, H)
    pos = p[k] + u * (p[k + 1] - p[k])

    vel, speed = _vertex_kinematics(p, T_s)
    w = min(max(u, 0.0), 1.0)
    vv = (1.0 - w) * vel[k] + w * vel[k + 1]
    sp = (1.0 - w) * speed[k] + w * speed[k + 1]
    theta = prev_theta
    norm = math.hypot(vv[0], vv[1])
    if norm > _EPS_SPEED and (norm >= creep_speed or vv[0] * math.cos(prev_theta)
                              + vv[1] * math.sin(prev_theta) >= 0.0):
        theta = math.atan2(vv[1], vv[0])
    return VehicleState(x=float(pos[0]), y=float(pos[1]), theta=float(theta), v=float(sp))


@dataclass(frozen=True)
class _PathPoint:
    """Projection of the vehicle on the plan's path."""

    s: float  # arc length of the projection [m]
    e: float  # signed cross-track error, > 0 when the vehicle is left of the path [m]
    psi: float  # path tangent heading at the projection [rad]
    kappa: float  # path curvature at the projection [1/m]


def _project(p: NDArray[np.float64], xy: NDArray[np.float64]) -> _PathPoint | None:
    """Nearest point of the plan's path (rays before the first / after the last sample).

    Tangent heading and curvature are smoothed: the tangent at a sample bisects the adjacent
    segments (endpoints chosen so the segment heading is the mean of its endpoint tangents, as on
    a circular arc), curvature at a sample is turning angle / mean adjacent segment length, and
    both are interpolated linearly in arc length along each segment.  Returns ``None`` if the
    plan does not move (no direction).
    """
    d_all = np.diff(p, axis=0)
    l_all = np.hypot(d_all[:, 0], d_all[:, 1])
    keep = l_all > _EPS_LEN
    if not np.any(keep):
        return None
    # Drop repeated points (standing parts of the plan) from the geometry.
    idx = np.concatenate(([0], np.flatnonzero(keep) + 1))
    q = p[idx]
    d = np.diff(q, axis=0)
    seg_len = np.hypot(d[:, 0], d[:, 1])
    s_vertex = np.concatenate(([0.0], np.cumsum(seg_len)))
    n = seg_len.size  # number of segments

    psi_seg = np.unwrap(np.arctan2(d[:, 1], d[:, 0]))
    tang = np.empty(n + 1)
    kap = np.zeros(n + 1)
    if n == 1:
        tang[:] = psi_seg[0]
    else:
        tang[1:-1] = 0.5 * (psi_seg[:-1] + psi_seg[1:])
        tang[0] = 2.0 * psi_seg[0] - tang[1]
        tang[-1] = 2.0 * psi_seg[-1] - tang[-2]
        kap[1:-1] = np.diff(psi_seg) / (0.5 * (seg_len[:-1] + seg_len[1:]))
        kap[0], kap[-1] = kap[1], kap[-2]

    # Projection parameter on every segment; first/last segments extend to rays.
    rel = xy - q[:-1]
    u = np.einsum("ij,ij->i", rel, d) / seg_len**2
    lo = np.zeros(n)
    hi = np.ones(n)
    lo[0], hi[-1] = -np.inf, np.inf
    u = np.clip(u, lo, hi)
    foot = q[:-1] + u[:, None] * d
    dist = np.hypot(xy[0] - foot[:, 0], xy[1] - foot[:, 1])
    j = int(np.argmin(dist))

    uj = float(u[j])
    cross = d[j, 0] * (xy[1] - q[j, 1]) - d[j, 1] * (xy[0] - q[j, 0])
    w = min(max(uj, 0.0), 1.0)
    return _PathPoint(
        s=float(s_vertex[j] + uj * seg_len[j]),
        e=math.copysign(float(dist[j]), cross),
        psi=float((1.0 - w) * tang[j] + w * tang[j + 1]),
        kappa=float((1.0 - w) * kap[j] + w * kap[j + 1]),
    )


@dataclass(frozen=True)
class TrackingController:
    """Low-level controller turning a planned trajectory into saturated (a, delta).

    Stateless, so one instance can serve any number of vehicles.

    **Steering** -- rear-axle ("Samson") kinematic feedback on the plan's path, matched to the
    bicycle model of :func:`~sumo_cfs.vehicle.model.bicycle_step` whose reference point moves on
    arcs of curvature ``tan(delta)/L``.  With ``e`` the signed cross-track error (left > 0),
    ``e_th = theta - psi`` the heading error and ``kappa_p`` the path curvature at the projection:

        kappa_cmd = kappa_p cos(e_th) / (1 - kappa_p e) - k_th e_th - k_e e sin(e_th)/e_th,
        delta     = atan(L kappa_cmd)   saturated to +-delta_max.

    The first term is the curvature feedforward that keeps the vehicle on the path; with the
    feedback terms ``V = k_e e^2/2 + e_th^2/2`` decreases as ``-k_th v e_th^2``, and the
    linearisation is ``e'' + k_th e' + k_e e = 0`` in arc length.  Gains are scheduled with
    speed, ``k_e = (omega_lat/v_g)^2`` and ``k_th = 2 zeta_lat omega_lat/v_g`` with
    ``v_g = max(v, v_floor)``, so the lateral error obeys ``e_tt + 2 zeta w e_t + w^2 e = 0`` in
    *time* at any speed above ``v_floor`` (below it the gains stop growing, keeping the steering
    calm at walking pace).  Defaults ``omega_lat = 2 rad/s``, ``zeta_lat = 1``: critically
    damped (no overshoot into the neighbouring lane), a 0.5 m offset decays below 0.05 m in
    ~2 s, and at 20 m/s a 0.5 m offset asks for only ~2 m/s^2 of lateral acceleration.

    **Speed** -- the plan is a *timed* trajectory (other vehicles plan against it), so the
    controller tracks both the plan's speed profile and its along-track position at time ``t``:

        a = a_ref + k_v (v_ref - v) + k_s clip(s_ref - s, +-s_err_max),   a saturated,

    where ``v_ref``/``a_ref`` come from the plan's sample speeds linearly interpolated in time,
    ``s_ref`` is the plan's arc length at time ``t`` and ``s`` that of the vehicle's projection.
    ``k_v = 2 omega_lon``, ``k_s = omega_lon^2`` (critically damped along-track error, default
    ``omega_lon = 1.5 rad/s``); clipping the position error bounds the catch-up speed to
    ``k_s s_err_max / k_v`` (0.375 m/s by default) after large disturbances or an infeasible
    (e.g. step-speed) plan.  Since the plan is
    re-issued from the current state every replanning step, ``s_ref - s`` stays small in closed
    loop and the law reduces to speed tracking with acceleration feedforward.
    """

    wheelbase: float
    limits: TrackingLimits = field(default_factory=TrackingLimits)
    omega_lat: float = 2.0  # [rad/s]
    zeta_lat: float = 1.0
    omega_lon: float = 1.5  # [rad/s]
    v_floor: float = 3.0  # [m/s]
    s_err_max: float = 0.5  # [m]

    def __post_init__(self) -> None:
        if self.wheelbase <= 0.0:
            raise ValueError(f"wheelbase must be > 0, got {self.wheelbase}")

    def control(
        self, state: VehicleState, plan: ArrayLike, plan_t0: float, t: float, T_s: float
    ) -> tuple[float, float]:
        """Return ``(a, delta)`` [m/s^2, rad] to follow ``plan`` from ``state`` at time ``t``."""
        p = _as_plan(plan)
        H = p.shape[0]
        lim = self.limits

        # Longitudinal reference at time t (speeds at samples, linear in time).
        _, speed = _vertex_kinematics(p, T_s)
        k, u = _segment_and_fraction((t - plan_t0) / T_s, H)
        inside = 0.0 <= u <= 1.0
        w = min(max(u, 0.0), 1.0)
        v_ref = (1.0 - w) * speed[k] + w * speed[k + 1]
        a_ref = (speed[k + 1] - speed[k]) / T_s if inside else 0.0
        seg_len = np.linalg.norm(np.diff(p, axis=0), axis=1)
        s_samples = np.concatenate(([0.0], np.cumsum(seg_len)))
        s_ref = s_samples[k] + u * seg_len[k]  # linear in time, extrapolated outside the plan

        proj = _project(p, np.array([state.x, state.y], dtype=float))
        k_v = 2.0 * self.omega_lon
        k_s = self.omega_lon**2
        if proj is None:  # standing plan: brake to a stop, wheels straight
            a = a_ref + k_v * (v_ref - state.v)
            return float(np.clip(a, lim.a_min, lim.a_max)), 0.0

        s_err = min(max(s_ref - proj.s, -self.s_err_max), self.s_err_max)
        a = a_ref + k_v * (v_ref - state.v) + k_s * s_err

        v_g = max(state.v, self.v_floor)
        k_e = (self.omega_lat / v_g) ** 2
        k_th = 2.0 * self.zeta_lat * self.omega_lat / v_g
        e_th = _wrap(state.theta - proj.psi)
        sinc = math.sin(e_th) / e_th if abs(e_th) > 1e-9 else 1.0
        # Clamp 1 - kappa e away from 0 (vehicle near the path's centre of curvature).
        denom = max(1.0 - proj.kappa * proj.e, 0.5)
        kappa_cmd = proj.kappa * math.cos(e_th) / denom - k_th * e_th - k_e * proj.e * sinc
        delta = math.atan(self.wheelbase * kappa_cmd)

        return (
            float(np.clip(a, lim.a_min, lim.a_max)),
            float(np.clip(delta, -lim.delta_max, lim.delta_max)),
        )

    __call__ = control
