"""The walker animation: a small GIF, and the drawn geometry."""

import numpy as np
import pytest
from PIL import Image

from passivewalk.presentation.animation import animate_walker, walker_segments
from passivewalk.analyses.trajectory import simulate_gait


def test_two_step_gif(preset, gait, tmp_path):
    path = animate_walker(preset.params, gait.state, 2, tmp_path / "walk.gif", fps=4, dpi=30,
                          figsize=(3, 2))
    assert path.exists() and path.stat().st_size < 5e6
    with Image.open(path) as im:
        assert im.format == "GIF"
        assert im.n_frames == 2 * 4 + 1
        frames = []
        for k in range(im.n_frames):
            im.seek(k)
            frames.append(np.asarray(im.convert("RGB"), dtype=float))
    # content, not only a file: every frame shows something (not blank), and the
    # walker moves from frame to frame
    for k, fr in enumerate(frames):
        assert fr.std() > 1.0, f"frame {k} is blank"
    moved = [np.abs(a - b).mean() for a, b in zip(frames, frames[1:])]
    assert min(moved) > 0.01, moved


def test_geometry(preset, gait):
    P = preset.params
    tr = simulate_gait(P, gait.state, 2, samples_per_step=20)
    for i in (0, 10, 25):
        s = walker_segments(tr, i)
        for leg in ("A", "B"):
            C, H = s[f"leg_{leg}"]
            assert np.linalg.norm(H - C) == pytest.approx(1 - P.R1, abs=1e-12)
            rim = s[f"rim_{leg}"]
            assert np.allclose(np.linalg.norm(rim - C, axis=1), P.R1, atol=1e-12)
        # the stance disc touches the ground at the contact point
        assert s["rim_A"][:, 2].min() == pytest.approx(0.0, abs=2e-3)
        assert s["rim_A"][:, 2].min() > -1e-9
        assert s["stance_leg"] == ("left" if tr.step[i] == 0 else "right")
        # hinge length is the hip width
        HA, HB = s["hinge"]
        assert np.linalg.norm(HA - HB) == pytest.approx(P.W, abs=1e-12)
