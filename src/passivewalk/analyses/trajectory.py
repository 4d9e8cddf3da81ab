"""Continuous trajectories of several steps: for Fig. 2 and the animation.

The step map works in a mirrored labelling (the stance leg is always "A", a
left leg; docs/model.md).  :func:`simulate_gait` runs a few steps from a state and
returns the motion of the *real* walker: every other step is un-mirrored
(y -> -y, so heading phi and bank psi change sign; pitch angles and heights do
not), and the steps are placed one after the other in the slope frame (the
new stance foot's contact point at heelstrike is the old swing foot's lowest
point P_B).

Dense samples.  ``Walker.step(x, record=N)`` keeps the integrator's accepted
states (about 35 per step at rtol = 1e-12).  Between them the state is a cubic
Hermite interpolant using the exact derivative f(x) at every recorded state
(scipy ``CubicHermiteSpline``); with steps of ~0.03 its error is ~1e-9, far
below plotting resolution, and the curve is the core solver's own trajectory
(same heelstrike time and state), not a second integration.  The stance
contact point rolls: its displacement is the integral of the velocity v_CA of
the stance foot's circle centre C_A (trapezoid rule on the dense samples, error ~1e-6 per step,
only used for drawing).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicHermiteSpline

from passivewalk.model.contact import contact_ratio
from passivewalk.model.dynamics import foot_height, frames, points, rhs, velocities
from passivewalk.model.parameters import Parameters
from passivewalk.solvers.stepmap import Options, Walker

__all__ = ["GaitTrajectory", "simulate_gait", "POINT_NAMES"]

#: Columns of ``dynamics.points``.
POINT_NAMES = ("C_A", "G_A", "H_A", "H_B", "G_B", "C_B", "P_B")


@dataclass(frozen=True)
class GaitTrajectory:
    """Dense samples of a few steps of the real (un-mirrored) walker.

    t : (n,) time since the start (non-dimensional); step : (n,) step index
    (0-based); x : (n, 8) the step map's state (mirrored labelling: stance leg A).
    mirror : (n,) +1 on even steps, -1 on odd ones (the real y is mirror * y).
    phi, psi : (n,) real heading and bank (mirror * model value).
    theta_st : (n,) stance-leg pitch; swing_angle : (n,) swing leg's pitch from
    the slope normal, theta_st + theta_sw - pi (the paper's Fig. 2a).
    clearance : (n,) swing-foot height h_sw.  stance_leg : (n,) "left"/"right".
    origin : (n, 3) slope-frame position of the stance contact point.
    points : (n, 3, 7) slope-frame positions of POINT_NAMES (real walker).
    frames : (n, 3, 6) R_A | R_B in the model's (mirrored) labelling.
    normal_force : (n,) normal ground force on the stance foot (m g);
    friction_ratio : (n,) |tangential| / normal ground force (``model.contact``).
    heelstrikes : times of the heelstrikes that ended each completed step.
    status : status of every step attempted ("ok", or the failure that ended it);
    reason : of the last step.
    """

    t: np.ndarray
    step: np.ndarray
    x: np.ndarray
    mirror: np.ndarray
    phi: np.ndarray
    psi: np.ndarray
    theta_st: np.ndarray
    swing_angle: np.ndarray
    clearance: np.ndarray
    stance_leg: np.ndarray
    origin: np.ndarray
    points: np.ndarray
    frames: np.ndarray
    heelstrikes: np.ndarray
    status: tuple[str, ...]
    reason: str
    params: Parameters
    normal_force: np.ndarray | None = None
    friction_ratio: np.ndarray | None = None
    extra: dict = field(default_factory=dict)

    @property
    def n_steps(self) -> int:
        """Completed steps."""
        return int(len(self.heelstrikes))

    def to_world(self, i: int, pts_model: np.ndarray) -> np.ndarray:
        """Slope-frame positions of points given relative to the stance contact point in
        the model's labelling (shape (..., 3)), at sample i."""
        m = np.array([1.0, self.mirror[i], 1.0])
        return self.origin[i] + np.asarray(pts_model) * m


def _dense_step(t_rec, x_rec, p, n_samples):
    """Uniform samples (n_samples, from 0 to the last recorded time) of one stance phase."""
    f_rec = np.empty_like(x_rec)
    for i in range(len(t_rec)):
        rhs(np.ascontiguousarray(x_rec[i]), p, f_rec[i])
    keep = np.concatenate([[True], np.diff(t_rec) > 0])
    t_rec, x_rec, f_rec = t_rec[keep], x_rec[keep], f_rec[keep]
    T = float(t_rec[-1])
    ts = np.linspace(0.0, T, max(2, int(n_samples)))
    if len(t_rec) < 2:
        return ts[:1], x_rec[:1]
    spl = CubicHermiteSpline(t_rec, x_rec, f_rec, axis=0)
    xs = spl(ts)
    xs[0] = x_rec[0]
    xs[-1] = x_rec[-1]
    return ts, xs


def simulate_gait(params: Parameters, x0, n_steps: int = 2, *, samples_per_step: int = 200,
                  options: Options | None = None, record: int = 20000) -> GaitTrajectory:
    """Dense trajectory of ``n_steps`` steps of the real walker from post-heelstrike x0.

    Stops early at a failing step (its stance phase up to the failure is kept,
    so a fall can be drawn).  samples_per_step : uniform samples per stance
    phase, both ends included (so heelstrike instants appear twice: pre-impact
    at the end of one step and post-impact at the start of the next; the
    configuration is the same).
    """
    if n_steps < 1:
        raise ValueError(f"n_steps must be >= 1, got {n_steps}")
    p = params.as_array()
    walker = Walker(params, options)
    x = np.array(x0, dtype=np.float64)
    cols = {k: [] for k in ("t", "step", "x", "mirror", "origin", "points", "frames",
                            "clear", "normal", "ratio")}
    offset = np.zeros(3)
    t_base = 0.0
    heel = []
    statuses = []
    reason = ""
    pts = np.empty((3, 7))
    fr = np.empty((3, 6))
    vel = np.empty((3, 5))
    for k in range(n_steps):
        r = walker.step(x, ground_tol=None if k == 0 else np.inf, record=record)
        statuses.append(r.status)
        reason = r.reason
        t_rec, x_rec = r.details["t"], r.details["x"]
        if len(t_rec) == 0:
            break
        ts, xs = _dense_step(t_rec, x_rec, p, samples_per_step)
        sgn = 1.0 if k % 2 == 0 else -1.0
        M = np.array([1.0, sgn, 1.0])
        n = len(ts)
        P = np.empty((n, 3, 7))
        F = np.empty((n, 3, 6))
        vca = np.empty((n, 3))
        h = np.empty(n)
        nf = np.empty(n)
        fr_ratio = np.empty(n)
        for i in range(n):
            q = np.ascontiguousarray(xs[i, :4])
            u = np.ascontiguousarray(xs[i, 4:])
            points(q, p, pts)
            frames(q, p, fr)
            velocities(q, u, p, vel)
            P[i] = pts
            F[i] = fr
            vca[i] = vel[:, 0]
            h[i] = foot_height(np.ascontiguousarray(xs[i]), p)
            nf[i], fr_ratio[i] = contact_ratio(np.ascontiguousarray(xs[i]), p)
        # Foot circle centre: C(t) = C(0) + int v_CA; contact = C(t) - C_A rel. contact.
        disp = np.zeros((n, 3))
        if n > 1:
            dt = np.diff(ts)[:, None]
            disp[1:] = np.cumsum(0.5 * dt * (vca[1:] + vca[:-1]), axis=0)
        contact = P[0, :, 0] + disp - P[:, :, 0]
        contact[:, 2] = 0.0          # the contact point is on the ground
        origin = offset + contact * M
        cols["t"].append(t_base + ts)
        cols["step"].append(np.full(n, k))
        cols["x"].append(xs)
        cols["mirror"].append(np.full(n, sgn))
        cols["origin"].append(origin)
        cols["points"].append(origin[:, :, None] + P * M[None, :, None])
        cols["frames"].append(F)
        cols["clear"].append(h)
        cols["normal"].append(nf)
        cols["ratio"].append(fr_ratio)
        if not r.success:
            break
        heel.append(t_base + ts[-1])
        # New stance contact: the swing foot's lowest point at heelstrike.
        offset = origin[-1] + P[-1, :, 6] * M
        offset[2] = 0.0
        t_base += ts[-1]
        x = r.state
    cat = {k: np.concatenate(v) for k, v in cols.items()}
    X = cat["x"]
    mirror = cat["mirror"]
    return GaitTrajectory(
        t=cat["t"], step=cat["step"], x=X, mirror=mirror,
        phi=mirror * X[:, 0], psi=mirror * X[:, 1], theta_st=X[:, 2].copy(),
        swing_angle=X[:, 2] + X[:, 3] - np.pi, clearance=cat["clear"],
        stance_leg=np.where(mirror > 0, "left", "right"),
        origin=cat["origin"], points=cat["points"], frames=cat["frames"],
        heelstrikes=np.array(heel), status=tuple(statuses), reason=reason, params=params,
        normal_force=cat["normal"], friction_ratio=cat["ratio"])
