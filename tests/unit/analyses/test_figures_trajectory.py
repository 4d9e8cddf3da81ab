"""Dense trajectories of the real (un-mirrored) walker, for Fig. 2 and the animation."""

import numpy as np
import pytest

from passivewalk.analyses.basin import project_to_section
from passivewalk.analyses.trajectory import simulate_gait


@pytest.fixture(scope="module")
def traj(preset, gait):
    return simulate_gait(preset.params, gait.state, 3, samples_per_step=60)


def test_steps_and_heelstrikes(traj, gait):
    assert traj.status == ("ok", "ok", "ok") and traj.n_steps == 3
    assert np.allclose(np.diff(np.r_[0, traj.heelstrikes]), gait.period, atol=1e-9)
    assert list(np.unique(traj.step)) == [0, 1, 2]
    assert list(traj.stance_leg[[0, 60, 120]]) == ["left", "right", "left"]


def test_clearance_and_fig2_quantities(traj, gait, p):
    # swing foot on the ground at both ends of each step, above it in between
    for k in range(3):
        h = traj.clearance[traj.step == k]
        assert abs(h[0]) < 1e-12 and abs(h[-1]) < 1e-10
        assert h[3:-3].min() > 0
    assert np.allclose(traj.swing_angle, traj.x[:, 2] + traj.x[:, 3] - np.pi)
    # the real heading and bank: a period-one gait of the mirrored map is a
    # two-step cycle of the real walker, continuous across heelstrikes
    i_end, i_start = 59, 60
    assert traj.phi[i_end] == pytest.approx(traj.phi[i_start], abs=1e-12)
    assert traj.psi[i_end] == pytest.approx(traj.psi[i_start], abs=1e-12)
    assert np.allclose(traj.phi[:60], -traj.phi[60:120], atol=1e-9)
    assert np.allclose(traj.phi[:60], traj.phi[120:180], atol=1e-9)


def test_dense_samples_follow_the_core_trajectory(preset, gait):
    # denser sampling gives the same curve: the interpolant is accurate
    a = simulate_gait(preset.params, gait.state, 1, samples_per_step=41)
    b = simulate_gait(preset.params, gait.state, 1, samples_per_step=81)
    assert np.allclose(a.x, b.x[::2], atol=1e-7, rtol=0)


def test_world_placement_is_continuous(traj):
    # at each heelstrike the drawn walker is the same before and after the leg swap
    swap = [5, 4, 3, 2, 1, 0]
    for k in range(2):
        i = np.flatnonzero(traj.step == k)[-1]
        before, after = traj.points[i][:, :6], traj.points[i + 1][:, swap]
        assert np.abs(before - after).max() < 1e-12
        # the new stance contact point is the old swing foot's lowest point
        assert np.allclose(traj.origin[i + 1], traj.points[i][:, 6], atol=1e-12)
    # straight-line walking downhill: the two-step displacement is along +x
    d = traj.origin[120] - traj.origin[0]
    assert d[0] > 0.4 and abs(d[1]) < 1e-6 and d[2] == 0


def test_falling_walker_stops(preset, gait):
    x = gait.state.copy()
    x[5] += 0.03                           # a bank-rate kick outside the basin
    x = project_to_section(x, preset.params).state
    tr = simulate_gait(preset.params, x, 6, samples_per_step=30)
    assert tr.status[-1] != "ok" and tr.n_steps == len(tr.status) - 1 < 6
    assert tr.reason and len(tr.t) > 0
    # the failing step's stance phase is kept, up to the failure
    assert (tr.step == tr.n_steps).sum() > 0
