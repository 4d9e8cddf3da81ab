"""The decay figure's late rate (:func:`late_decay_rate`), recomputed independently.

Synthetic curves with a known rate (and a transient, gaps, failures) pin the
formula: the mean contraction per step over the second half of the curve.  On the
paper's gait the rate of the nonlinear decay is compared with the linearised one,
|J^n e0| from the exact Jacobian's powers (another route to the same number), and
the caption's claim that it approaches max|lambda| is checked on the linearisation
over many steps.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from passivewalk.analyses.basin import perturbation_decay
from passivewalk.analyses.decay import DECAY_COLUMNS, late_decay_rate, solve_decay
from passivewalk.model.names import STATE_NAMES


def _curve(d, steps=None):
    steps = np.arange(len(d)) if steps is None else np.asarray(steps)
    return pd.DataFrame({"step": steps, "dist_max": np.asarray(d, float)})


@pytest.mark.parametrize("n", [4, 9, 30, 31])
def test_geometric_curve_gives_its_ratio(n):
    assert late_decay_rate(_curve(3e-3 * 0.8 ** np.arange(n))) == pytest.approx(0.8, rel=1e-12)


def test_only_the_second_half_counts():
    # 0.5 per step for steps 0..10, then 0.9 per step for 11..21: second half from step 11
    n = np.arange(22)
    d = np.where(n <= 10, 0.5 ** n, 0.5 ** 10 * 0.9 ** (n - 10))
    assert late_decay_rate(_curve(d)) == pytest.approx(0.9, rel=1e-12)
    # the whole curve's mean rate is something else
    assert (d[-1] / d[0]) ** (1 / 21) < 0.7


def test_gaps_and_failures_are_skipped_by_step_number():
    # 0.5 per step up to step 11, then 0.7 per step
    n = np.arange(21)
    d = np.where(n <= 11, 0.5 ** n, 0.5 ** 11 * 0.7 ** (n - 11))
    d[5] = np.nan                    # a missing row in the first half
    d[20] = np.nan                   # the failed last step (NaN distance)
    d[3] = 0.0                       # exactly on q*: no rate information
    # 18 finite positive rows (steps 0..19 without 3 and 5): the second half starts at
    # the tenth of them, step 11, and ends at step 19 (counting the zero row would
    # start it at step 10, inside the 0.5 part)
    assert late_decay_rate(_curve(d)) == pytest.approx(0.7, rel=1e-12)
    steps = [0, 2, 4, 8, 16, 32]     # uneven steps: per step, not per row
    assert late_decay_rate(_curve(0.9 ** np.array(steps), steps)) == pytest.approx(0.9, rel=1e-12)


def test_too_short_is_nan():
    assert np.isnan(late_decay_rate(_curve([1.0, 0.5, 0.25])))
    assert np.isnan(late_decay_rate(_curve([1.0, 0.5, np.nan, 0.25, np.nan])))
    assert late_decay_rate(_curve([1.0, 0.5, 0.25, 0.125])) == pytest.approx(0.5)


def _linear_rate(J, e0, n_steps):
    """late_decay_rate's definition applied to the linearised distances |J^n e0|_max."""
    d = [np.max(np.abs(e0))]
    e = e0.copy()
    for _ in range(n_steps):
        e = J @ e
        d.append(np.max(np.abs(e)))
    m = len(d) // 2
    return (d[-1] / d[m]) ** (1.0 / (n_steps - m))


@pytest.mark.parametrize("pert,n_steps,tol", [({"psi": 1e-4}, 60, 2e-4),
                                              ({"psi": 0.002}, 60, 2e-3)])
def test_nonlinear_late_rate_matches_the_linearised_one(gait, preset, pert, n_steps, tol):
    df = perturbation_decay(gait, preset.params, pert, n_steps=n_steps)
    assert (df["status"].iloc[1:] == "ok").all()
    e0 = df[[f"x_{n}" for n in STATE_NAMES]].iloc[0].to_numpy() - gait.state
    rate = late_decay_rate(df)
    assert rate == pytest.approx(_linear_rate(gait.jacobian, e0, n_steps), abs=tol)
    # the decay table of the job carries the same curve
    frame = solve_decay([("p", pert)], gait.state, preset.params, n_steps=n_steps)
    assert late_decay_rate(frame) == rate


def test_late_rate_approaches_max_abs_eigenvalue(gait):
    """The caption's claim, on the linearisation (no integration noise): the late rate
    oscillates about max|lambda| (a complex pair leads) and the oscillation shrinks
    like 1/n."""
    e0 = np.zeros(8)
    e0[1] = 1.0
    rho = gait.max_abs_eigenvalue
    errs = [abs(_linear_rate(gait.jacobian, e0, n) - rho) for n in (400, 1600)]
    assert errs[0] < 2e-3 and errs[1] < 5e-4


def test_solve_decay_rows_name_their_perturbation_and_failures(gait, preset):
    import json
    perts = [("small", {"psi": 1e-4}), ("off", {"dtheta_sw": 50.0})]
    frame = solve_decay([perts[0], ("bank", {"psi": 2.0}), perts[1]], gait.state, preset.params,
                        n_steps=3)
    assert list(frame.groupby("label", sort=False).groups) == ["small", "bank", "off"]
    small = frame[frame["label"] == "small"]
    assert list(small["step"]) == [0, 1, 2, 3] and list(small["status"]) == ["start"] + ["ok"] * 3
    assert (small["reason"] == "").all()
    assert json.loads(small["perturbation"].iloc[0]) == {"psi": 1e-4}
    off = frame[frame["label"] == "off"]
    assert list(off["status"]) == ["start", "stance_liftoff"] and list(off["step"]) == [0, 1]
    assert np.isnan(off["dist_max"].iloc[1]) and np.isnan(off["dist_2"].iloc[1])
    assert off["dist_2"].iloc[0] >= off["dist_max"].iloc[0] >= 50.0
    assert list(off["reason"]) == ["", "step 1: stance_liftoff"]
    bank = frame[frame["label"] == "bank"]                  # |psi| >= pi/2: not on the section
    assert list(bank["step"]) == [0] and list(bank["status"]) == ["invalid_state"]
    assert bank["reason"].iloc[0].startswith("perturbation cannot be put on the section")
    assert json.loads(off["perturbation"].iloc[0]) == {"dtheta_sw": 50.0}
    none = solve_decay(perts, None, None, n_steps=3, no_gait="no gait at the seed")
    assert list(none["step"]) == [0, 0] and list(none["status"]) == ["no_gait"] * 2
    assert list(none["reason"]) == ["no gait at the seed"] * 2
    assert list(none["label"]) == ["small", "off"]
    assert [json.loads(p) for p in none["perturbation"]] == [{"psi": 1e-4}, {"dtheta_sw": 50.0}]
    assert str(none["step"].dtype) == "int64"
    assert list(frame.columns) == list(DECAY_COLUMNS) == list(none.columns)
    # the step-map options reach the steps
    from passivewalk.solvers.stepmap import Options
    short = solve_decay(perts[:1], gait.state, preset.params, n_steps=2,
                        options=Options(max_steps=5))
    assert list(short["status"]) == ["start", "max_steps"]


def test_perturbation_as_an_array_is_the_same_as_a_dict(gait, preset):
    d = np.zeros(8)
    d[1], d[4] = 1e-3, -2e-3
    a = perturbation_decay(gait, preset.params, d, n_steps=2)
    b = perturbation_decay(gait, preset.params, {"psi": 1e-3, "dphi": -2e-3}, n_steps=2)
    pd.testing.assert_frame_equal(a, b)
    assert len(a) == 3 and a["dist_max"].iloc[0] >= 2e-3      # theta_sw re-solved on the section
