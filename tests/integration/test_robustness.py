"""Property-based tests of every input boundary of the core and the CLI.

Each case either works or fails with a named, one-line reason; none raises an
unexpected exception, and the step map always returns (bounded by t_max and
max_steps).  The number of cases run is printed in the terminal summary.
"""

import math
import re
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from passivewalk import STATUS_NAMES, Options, Walker, find_fixed_point, get_preset
from passivewalk.cli import main
from passivewalk.model.parameters import PARAM_NAMES, ParameterError, Parameters

from conftest import count_case as count  # noqa: E402

PRESET = get_preset("coleman2001")
BASE = PRESET.params.as_dict()
STATE = np.array(PRESET.state)
any_float = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.floats(min_value=-1e3, max_value=1e3),
    st.sampled_from([0.0, -0.0, 1e-300, -1e-300, 1e300, math.pi / 2, 1.0 - 1e-16]),
)
FAST = settings(max_examples=150, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


def _nudged(draw_dict):
    d = dict(BASE)
    d.update(draw_dict)
    return d


def _expected_problem(d):
    """The first field that makes parameters d invalid, by the documented rules
    (Parameters' docstring, docs/model.md), or None when they are valid.  Independent of
    the validator: Cholesky for positive definiteness, and the second-moment tensor
    S = tr(I)/2 - I (positive semidefinite iff the principal moments satisfy the
    triangle inequality) for realizability; a margin of 1e-9 around the inertia boundaries is
    left undecided ("?")."""
    for n in PARAM_NAMES:
        if not math.isfinite(d[n]):
            return n
    if abs(d["alpha"]) >= math.pi / 2:
        return "alpha"
    if d["W"] < 0:
        return "W"
    if d["R1"] < 0:
        return "R1"
    if d["R2"] < 0:
        return "R2"
    if not d["R1"] + d["R2"] < 1:          # the foot stays below the hip
        return "R1, R2"
    I = np.array([[d["Ixx"], d["Ixy"], d["Ixz"]], [d["Ixy"], d["Iyy"], d["Iyz"]],
                  [d["Ixz"], d["Iyz"], d["Izz"]]])
    with np.errstate(all="ignore"):
        huge = not np.all(np.isfinite(I @ I))
    if huge:
        return "?"
    scale = max(1e-300, np.abs(I).max())
    def psd_margin(A, shift):
        try:
            np.linalg.cholesky(A + shift * np.eye(3))
            return True
        except np.linalg.LinAlgError:
            return False
    if not psd_margin(I, -1e-9 * scale):
        return "?" if psd_margin(I, 1e-9 * scale) else "inertia"
    S = np.trace(I) / 2 * np.eye(3) - I
    tol = 1e-4      # documented allowance on I3 - I1 - I2 (= -2 lambda_min(S))
    if not psd_margin(S, tol / 2 - 1e-9 * scale):
        return "?" if psd_margin(S, tol / 2 + 1e-9 * scale) else "inertia"
    return None


def test_expected_problem_rules_on_known_cases():
    assert _expected_problem(BASE) is None                       # the paper's (warns)
    assert _expected_problem({**BASE, "W": -0.1}) == "W"
    assert _expected_problem({**BASE, "R1": 1.0}) == "R1, R2"
    assert _expected_problem({**BASE, "Iyy": -0.1}) == "inertia"
    assert _expected_problem({**BASE, "Iyy": 0.01}) == "inertia"    # triangle broken
    assert _expected_problem({**BASE, "Ixx": math.nan}) == "Ixx"


# Boundary cases random floats rarely hit (found by mutmut: |alpha| < pi/3 instead of
# pi/2, a singular inertia tensor accepted, messages lost), with the outcome decided by
# hand from the documented rules (None: valid; else the field the error must name).
BOUNDARY = [
    ({"alpha": 1.2}, None), ({"alpha": -1.5}, None), ({"alpha": math.pi / 2}, "alpha"),
    ({"alpha": -math.pi / 2}, "alpha"), ({"W": 0.0}, None), ({"W": -1e-12}, "W"),
    ({"R1": 0.0}, None), ({"R1": 0.999}, None), ({"R1": 1.0}, "R1, R2"), ({"R1": -1e-12}, "R1"),
    ({"R2": 1e-9}, None), ({"R2": -1e-12}, "R2"), ({"R1": 0.0, "R2": 0.0}, None),
    ({"R1": 0.5, "R2": 0.5}, "R1, R2"), ({"R1": 0.0, "R2": 0.3}, None),
    ({"Ixx": 0.0, "Iyy": 0.0, "Izz": 0.0, "Ixy": 0.0, "Ixz": 0.0, "Iyz": 0.0}, "inertia"),
    ({"Ixx": 0.1, "Iyy": 0.1, "Izz": 0.0, "Ixy": 0.0, "Ixz": 0.0, "Iyz": 0.0}, "inertia"),
    ({"Ixx": 0.1, "Iyy": 0.1, "Izz": 0.2, "Ixy": 0.0, "Ixz": 0.0, "Iyz": 0.0}, None),  # I3 = I1+I2
    ({"Ixx": 0.1, "Iyy": 0.1, "Izz": 0.21, "Ixy": 0.0, "Ixz": 0.0, "Iyz": 0.0}, "inertia"),
    ({"W": "abc"}, "W"), ({"Zcm": None}, "Zcm"),
]


@pytest.mark.parametrize("changes, expected", BOUNDARY, ids=[str(c) for c, _ in BOUNDARY])
def test_boundary_parameters_are_accepted_iff_valid(changes, expected):
    d = _nudged(changes)
    if all(isinstance(v, float) for v in changes.values()):
        assert _expected_problem(d) in (expected, "?")      # the predicate agrees
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            Parameters(**d)
    except ParameterError as exc:
        assert expected is not None, f"valid {changes} rejected: {exc}"
        if expected == "inertia":
            assert "inertia" in str(exc) or "principal moments" in str(exc)
        else:
            assert re.search(rf"parameters? {re.escape(expected)}:", str(exc)), str(exc)
    else:
        assert expected is None, f"invalid {changes} accepted ({expected})"


def test_from_array_length_error_names_the_count():
    with pytest.raises(ParameterError, match="expected 13 parameter values, got 12"):
        Parameters.from_array(PRESET.params.as_array()[:12])


@FAST
@given(st.dictionaries(st.sampled_from(PARAM_NAMES), any_float, max_size=4))
def test_random_parameters_are_accepted_iff_valid(changes):
    """Outcome decided first by an independent predicate, then asserted both ways:
    valid parameters construct; invalid ones raise a one-line error naming the field."""
    count("parameters")
    d = _nudged(changes)
    expected = _expected_problem(d)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            Parameters(**d)
    except ParameterError as exc:
        msg = str(exc)
        assert expected is not None, f"valid parameters {changes} rejected: {msg}"
        assert "\n" not in msg
        if expected == "inertia":
            assert "inertia" in msg or "principal moments" in msg, msg
        elif expected != "?":
            assert re.search(rf"parameters? {re.escape(expected)}:", msg), (expected, msg)
    else:
        assert expected in (None, "?"), f"invalid parameters {changes} accepted ({expected})"


# Relative perturbations of the paper's parameters that stay valid often enough
# to exercise the dynamics: near-singular inertia, extreme slopes, foot radii near the limits.
valid_changes = st.fixed_dictionaries({}, optional={
    "alpha": st.floats(min_value=-1.5, max_value=1.5),
    "R1": st.floats(min_value=0.0, max_value=0.999),
    "W": st.floats(min_value=0.0, max_value=3.0),
    "Zcm": st.floats(min_value=-2, max_value=2),
    "Ycm": st.floats(min_value=-2, max_value=2),
    "Iyy": st.floats(min_value=1e-6, max_value=0.2),
    "Iyz": st.floats(min_value=-0.2, max_value=0.2),
})


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(valid_changes)
def test_step_map_with_odd_parameters_returns_a_status(changes):
    count("odd-parameter steps")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            params = Parameters(**_nudged(changes))
    except ParameterError:
        return
    r = Walker(params, Options(max_steps=4000)).step(STATE, ground_tol=math.inf)
    assert r.status in STATUS_NAMES.values()
    assert r.reason and "\n" not in r.reason
    if r.success:
        assert np.all(np.isfinite(r.state)) and r.period > 0


walker = Walker(PRESET.params, Options(max_steps=4000))


@FAST
@given(st.lists(any_float, min_size=8, max_size=8))
def test_random_states_give_a_status(values):
    count("random states")
    x = np.array(values)
    r = walker.step(x)
    assert r.status in STATUS_NAMES.values()
    assert r.reason
    if not np.all(np.isfinite(x)):
        assert r.status == "invalid_state"
    if r.success:
        assert np.all(np.isfinite(r.state))


@settings(max_examples=100, deadline=None)
@given(st.lists(st.floats(min_value=-0.3, max_value=0.3), min_size=8, max_size=8))
def test_perturbed_gait_states_give_a_status(delta):
    count("perturbed states")
    r = walker.step(STATE + np.array(delta), ground_tol=math.inf)
    assert r.status in STATUS_NAMES.values()
    if r.success:
        assert r.period > 0 and np.all(np.isfinite(r.state))


@settings(max_examples=15, deadline=None)
@given(st.lists(st.floats(min_value=-0.05, max_value=0.05), min_size=8, max_size=8))
def test_newton_from_perturbed_guesses_never_raises(delta):
    count("Newton guesses")
    fp = find_fixed_point(walker, STATE + np.array(delta), max_iter=8)
    assert fp.status in {"ok", "not_converged", *STATUS_NAMES.values()}
    if fp.success:
        assert fp.residual <= 1e-12


cli_token = st.one_of(
    st.sampled_from(["fixed-point", "step", "reproduce", "--set", "--state", "--json",
                     "--preset", "--rtol", "--atol", "alpha=0.07", "W=-1", "beta=2", "R1=1",
                     "coleman2001", "x", "1,2,3", "nan", "--jacobian", "fd", "exact", "-h"]),
    st.text(alphabet=st.characters(codec="ascii", exclude_characters="\x00"), max_size=12),
)


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(cli_token, max_size=5))
def test_cli_never_tracebacks(argv):
    count("CLI argument lists")
    try:
        code = main(argv)
    except SystemExit as e:      # --help / --version
        assert e.code in (0, None)
        return
    assert code in (0, 1, 2)
