"""The compiled location of the contact extrema (``solvers.metrics.stance_metrics``)
against an independent Python reference on the same dense output.

The reference (``_reference``, here only) samples the normal force and the friction
ratio through ``DenseStance.contact`` (Python segment look-up, one compiled call per
point), takes the sampled local extrema (endpoints included), the three best, and
refines each with ``scipy.optimize.minimize_scalar(method="bounded")``, xatol 1e-10,
on its two neighbouring samples.  Gaits: the paper's (disc feet), toroidal feet
(R2 = 0.02) and point feet (R1 = R2 = 0), whose least normal force is at the
heelstrike itself (an endpoint extremum: no refinement can beat it).
"""

import warnings

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from passivewalk import Walker, find_fixed_point
from passivewalk.model.parameters import ParameterWarning
from passivewalk.solvers.continuation import continue_gait
from passivewalk.solvers.metrics import XATOL, record_stance, stance_metrics

FEET = {"disc": {}, "torus": {"R2": 0.02}, "point": {"R1": 0.0, "R2": 0.0}}


def _reference(ds, n_sample=8, xatol=XATOL, n_best=3):
    """(t_min_N, min_N, t_max_ratio, max_ratio) in plain Python + scipy."""
    T = [ds.t[j] + (i / n_sample) * (ds.t[j + 1] - ds.t[j])
         for j in range(len(ds.F)) for i in range(n_sample)] + [ds.t[-1]]
    T = np.array(T)
    V = np.array([ds.contact(t) for t in T])
    V[-1] = ds.contact(ds.t[-1])
    out = []
    for which, sign in ((0, 1.0), (1, -1.0)):
        W = sign * V[:, which]
        n = len(W)
        cand = [i for i in range(n) if (i == 0 or W[i] <= W[i - 1])
                and (i == n - 1 or W[i] <= W[i + 1])]
        cand = sorted(cand, key=lambda i: W[i])[:n_best]
        k = int(np.argmin(W))
        best_t, best_w = T[k], W[k]
        for i in cand:
            lo, hi = T[max(i - 1, 0)], T[min(i + 1, n - 1)]
            if hi <= lo:
                continue
            r = minimize_scalar(lambda t: sign * ds.contact(t)[which], bounds=(lo, hi),
                                method="bounded", options={"xatol": xatol, "maxiter": 200})
            if r.fun < best_w:
                best_t, best_w = float(r.x), float(r.fun)
        out += [best_t, sign * best_w]
    return tuple(out)


@pytest.fixture(scope="module")
def stances(preset):
    out = {}
    x = np.array(preset.state)
    for name, changes in FEET.items():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ParameterWarning)
            params = preset.params.replace(**changes)
        if changes:
            cont = continue_gait(Walker, preset.params, x, params)
            assert cont.success, cont.reason
            fp = cont.fixed_point
        else:
            fp = find_fixed_point(Walker(params), x)
        assert fp.success, fp.reason
        res, ds = record_stance(Walker(params), fp.state)
        assert res.success, res.reason
        out[name] = ds
    return out


@pytest.mark.parametrize("foot", list(FEET))
def test_compiled_location_matches_the_scipy_reference(stances, foot):
    ds = stances[foot]
    tN, vN, tR, vR = stance_metrics(ds)
    rtN, rvN, rtR, rvR = _reference(ds)
    assert abs(vN - rvN) <= 1e-9 and abs(vR - rvR) <= 1e-9, (vN - rvN, vR - rvR)
    assert abs(tN - rtN) <= 1e-8 and abs(tR - rtR) <= 1e-8, (tN - rtN, tR - rtR)
    # the located values are the quantities at the located times
    assert ds.contact(tN)[0] == pytest.approx(vN, abs=1e-15)
    assert ds.contact(tR)[1] == pytest.approx(vR, abs=1e-15)
    # interior extrema are refined below the sampled ones; none is worse
    assert vN <= rvN + 1e-12 and vR >= rvR - 1e-12
    assert all(isinstance(v, float) for v in (tN, vN, tR, vR))


def test_point_feet_least_normal_force_is_at_the_heelstrike(stances):
    ds = stances["point"]
    tN, vN, _, _ = stance_metrics(ds)
    assert tN == ds.t[-1]
    assert vN == ds.contact(ds.t[-1])[0]


def test_interior_extrema_are_located_not_sampled(stances):
    """Against the best of the samples alone, the located extremum is better (the
    refinement ran) but only by the sampling error (it is the same extremum)."""
    ds = stances["disc"]
    tN, vN, tR, vR = stance_metrics(ds)
    assert ds.t[0] < tN < ds.t[-1] and ds.t[0] < tR < ds.t[-1]
    fine = np.linspace(max(tN - 1e-3, ds.t[0]), min(tN + 1e-3, ds.t[-1]), 2001)
    N = np.array([ds.contact(t)[0] for t in fine])
    assert vN <= N.min() + 1e-15 and N.min() - vN < 1e-10


@pytest.mark.parametrize("foot", ["disc", "torus"])
def test_state_range_is_located_on_the_dense_output(stances, foot):
    """Each component's least and greatest value over the stance phase: never inside
    the range of the step boundaries' values, and equal to a brute-force search of
    the dense output (100 points per step, then a fine grid around the best one)."""
    from passivewalk.solvers.metrics import state_range

    ds = stances[foot]
    lo, hi = state_range(ds)
    assert np.all(lo <= ds.y.min(axis=0)) and np.all(hi >= ds.y.max(axis=0))
    T = np.concatenate([np.linspace(ds.t[j], ds.t[j + 1], 100, endpoint=False)
                        for j in range(len(ds.F))] + [ds.t[-1:]])
    X = np.array([ds.state(t) for t in T])
    interior = 0
    for c in range(8):
        for sign, got in ((1.0, lo[c]), (-1.0, hi[c])):
            k = int(np.argmin(sign * X[:, c]))
            fine = np.linspace(T[max(k - 1, 0)], T[min(k + 1, len(T) - 1)], 2001)
            brute = min(sign * ds.state(t)[c] for t in fine)
            assert sign * got <= brute + 1e-15 and brute - sign * got < 1e-12, (c, sign)
            interior += ds.t[0] < T[k] < ds.t[-1]
    assert interior >= 4          # most extrema of a gait lie inside the stance phase
