"""Animation of the walker walking: a GIF drawn with matplotlib's 3D axes (PillowWriter).

Drawn per frame: each leg as a line from its disc centre to its hip, its disc
foot (radius R1, in the leg's x-z plane), the outboard mass of each leg (a
strut from the leg at height Z_cm to the leg's centre of mass, with a ball
there), and the hinge between the hips; the left leg is blue, the right one
red.  The slope is drawn as a grey plane with lines across it, and the
contact points of past heelstrikes as footprints.  The scene is shown with
gravity vertical (the slope tilted by alpha), from a fixed camera covering all
steps.  The motion comes from :func:`passivewalk.analyses.trajectory.simulate_gait`
(the core step map's own trajectory, un-mirrored and placed step after step).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from matplotlib.animation import FuncAnimation, PillowWriter
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from passivewalk.model.parameters import Parameters
from passivewalk.solvers.stepmap import Options
from passivewalk.analyses.trajectory import GaitTrajectory, simulate_gait

__all__ = ["animate_walker", "walker_segments"]

LEFT_COLOR = "#2166ac"
RIGHT_COLOR = "#b2182b"
_N_RIM = 25


def _display(p, alpha):
    """Slope-frame points (..., 3) -> display coordinates with gravity along -Z."""
    p = np.asarray(p)
    ca, sa = np.cos(alpha), np.sin(alpha)
    X = ca * p[..., 0] + sa * p[..., 2]
    Z = -sa * p[..., 0] + ca * p[..., 2]
    return np.stack([X, p[..., 1], Z], axis=-1)


def walker_segments(traj: GaitTrajectory, i: int) -> dict:
    """Slope-frame polylines of the walker at sample i: for leg "A" (stance) and "B"
    (swing): "leg" (foot circle centre -> hip), "rim" (the foot's outline in the leg's
    plane: radius R1 + R2 about the tube-centre circle's centre, closed), "strut" (leg axis at
    Z_cm -> centre of mass); "hinge" (hip A -> hip B); "mass_A", "mass_B" points;
    "stance_leg" ("left"/"right", the real identity of A)."""
    P = traj.params
    R1, R2, Zcm = P.R1, P.R2, P.Zcm
    F = traj.frames[i]
    RA, RB = F[:, :3], F[:, 3:]
    # Points relative to the contact point, model labelling: recompute from the
    # stored world points (undo the placement) to stay consistent with them.
    rel = (traj.points[i] - traj.origin[i][:, None]) * np.array([1.0, traj.mirror[i], 1.0])[:, None]
    CA, GA, HA, HB, GB, CB = (rel[:, j] for j in range(6))
    s = np.linspace(0, 2 * np.pi, _N_RIM)
    out = {}
    for name, C, R, G, H in (("A", CA, RA, GA, HA), ("B", CB, RB, GB, HB)):
        O = C - R[:, 2] * (R1 + R2)        # body origin: C is body point (0, 0, R1 + R2)
        S = O + R[:, 2] * Zcm
        rim = C[None, :] + (R1 + R2) * (np.cos(s)[:, None] * R[:, 0][None, :] +
                                 np.sin(s)[:, None] * R[:, 2][None, :])
        out[f"leg_{name}"] = traj.to_world(i, np.stack([C, H]))
        out[f"rim_{name}"] = traj.to_world(i, rim)
        out[f"strut_{name}"] = traj.to_world(i, np.stack([S, G]))
        out[f"mass_{name}"] = traj.to_world(i, G[None, :])
    out["hinge"] = traj.to_world(i, np.stack([HA, HB]))
    out["stance_leg"] = str(traj.stance_leg[i])
    return out


def _frame_indices(traj: GaitTrajectory, frames_per_step: int) -> np.ndarray:
    idx = []
    steps = np.unique(traj.step)
    for k in steps:
        rows = np.flatnonzero(traj.step == k)
        last = k == steps[-1]
        n = frames_per_step + (1 if last else 0)
        pick = np.linspace(rows[0], rows[-1], n + (0 if last else 1)).round().astype(int)
        idx.extend(pick if last else pick[:-1])
    return np.array(idx, dtype=int)


def animate_walker(params: Parameters, x_star, n_steps: int = 6, path="walker.gif",
                   fps: int = 15, *, frames_per_step: int | None = None, dpi: int = 80,
                   figsize=(6.0, 4.2), elev: float = 12.0, azim: float = -75.0,
                   zoom: float = 1.4,
                   options: Options | None = None, trajectory: GaitTrajectory | None = None,
                   title: str | None = None, progress=None) -> Path:
    """Write a GIF of the walker taking ``n_steps`` steps from post-heelstrike x_star.

    frames_per_step : default ``fps`` (one step per second of animation; the
    paper's step takes ~1 time unit sqrt(l/g)).  ``trajectory`` : reuse a
    :func:`~passivewalk.analyses.trajectory.simulate_gait` result instead of simulating.
    A failing step (a perturbed state that falls) is drawn up to the failure.
    progress : None, True (stderr) or a callable taking a message.
    Returns the path.  Defaults: 6 steps, 91 frames of 480x336 px, ~0.45 MB, ~3 s.
    """
    t0 = time.perf_counter()
    if progress is True:
        import sys
        say = lambda m: print(m, file=sys.stderr, flush=True)  # noqa: E731
    else:
        say = progress if callable(progress) else None
    traj = trajectory if trajectory is not None else simulate_gait(
        params, x_star, n_steps, samples_per_step=max(60, 4 * (frames_per_step or fps)),
        options=options)
    fps = int(fps)
    fpstep = int(frames_per_step or fps)
    if fps < 1 or fpstep < 1:
        raise ValueError("fps and frames_per_step must be >= 1")
    idx = _frame_indices(traj, fpstep)
    alpha = params.alpha
    segs = [walker_segments(traj, i) for i in idx]
    # Scene bounds from every drawn point.
    allp = np.concatenate([np.concatenate([v for k, v in s.items() if k != "stance_leg"])
                           for s in segs])
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = 0.1
    gx = (lo[0] - 0.15, hi[0] + 0.15)
    gy = (lo[1] - pad, hi[1] + pad)
    ground = np.array([[gx[0], gy[0], 0], [gx[1], gy[0], 0], [gx[1], gy[1], 0],
                       [gx[0], gy[1], 0]])
    D = lambda p: _display(p, alpha)  # noqa: E731
    gd = D(ground)
    scene = np.concatenate([D(allp), gd])
    slo, shi = scene.min(axis=0), scene.max(axis=0)

    fig = Figure(figsize=figsize)
    # Draw in the order added (ground first): 3D depth sorting of a large ground
    # polygon against thin lines is unreliable.
    ax = fig.add_subplot(projection="3d", computed_zorder=False)
    ax.set_xlim(slo[0], shi[0])
    ax.set_ylim(slo[1], shi[1])
    ax.set_zlim(slo[2], shi[2])
    ax.set_box_aspect(tuple(np.maximum(shi - slo, 1e-3)), zoom=zoom)
    ax.view_init(elev=elev, azim=azim)
    ax.set_axis_off()
    fig.subplots_adjust(0, 0, 1, 1)
    ax.add_collection3d(Poly3DCollection([gd], facecolor="0.85", edgecolor="0.6", alpha=0.9))
    for xv in np.arange(np.ceil(gx[0] / 0.25) * 0.25, gx[1], 0.25):
        ln = D(np.array([[xv, gy[0], 0], [xv, gy[1], 0]]))
        ax.plot(ln[:, 0], ln[:, 1], ln[:, 2], color="0.7", lw=0.6)
    # footprints: contact points at heelstrikes
    steps_idx = [np.flatnonzero(traj.step == k)[0] for k in np.unique(traj.step)]
    prints = D(traj.origin[steps_idx])
    foot_sc = ax.plot([], [], [], "o", color="0.35", ms=3)[0]

    def line(**kw):
        return ax.plot([], [], [], **kw)[0]

    art = {}
    for nm in ("A", "B"):
        art[f"leg_{nm}"] = line(lw=3.0, solid_capstyle="round")
        art[f"rim_{nm}"] = line(lw=1.6)
        art[f"strut_{nm}"] = line(lw=1.0)
        art[f"mass_{nm}"] = line(marker="o", ms=6, ls="")
    art["hinge"] = line(lw=3.0, color="k")
    label = fig.text(0.02, 0.95, "", fontsize=8)
    if title:
        fig.text(0.02, 0.02, title, fontsize=8)

    def draw(f):
        s = segs[f]
        i = idx[f]
        colA = LEFT_COLOR if s["stance_leg"] == "left" else RIGHT_COLOR
        colB = RIGHT_COLOR if colA == LEFT_COLOR else LEFT_COLOR
        for key, a in art.items():
            p = D(s[key])
            a.set_data_3d(p[:, 0], p[:, 1], p[:, 2])
            if key.endswith("A"):
                a.set_color(colA)
            elif key.endswith("B"):
                a.set_color(colB)
        k = int(traj.step[i])
        n_prints = sum(1 for j in steps_idx if j <= i)
        fp = prints[:n_prints]
        foot_sc.set_data_3d(fp[:, 0], fp[:, 1], fp[:, 2])
        label.set_text(f"step {k + 1}, stance: {s['stance_leg']}   τ = {traj.t[i]:.2f}")
        return list(art.values())

    anim = FuncAnimation(fig, draw, frames=len(idx), interval=1000 / fps, blit=False)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    last = [time.perf_counter()]

    def cb(i, n):
        if say and (time.perf_counter() - last[0] > 2.0 or i + 1 == n):
            last[0] = time.perf_counter()
            say(f"animation: frame {i + 1}/{n} ({time.perf_counter() - t0:.1f} s)")

    anim.save(path, writer=PillowWriter(fps=fps), dpi=dpi, progress_callback=cb)
    return path
