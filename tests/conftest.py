"""Shared fixtures: the paper's preset, a walker, and its converged gait (computed once)."""

import numpy as np
import pytest

from passivewalk import Walker, find_fixed_point, get_preset


@pytest.fixture(scope="session")
def preset():
    return get_preset("coleman2001")


@pytest.fixture(scope="session")
def p(preset):
    return preset.params.as_array()


@pytest.fixture(scope="session")
def walker(preset):
    return Walker(preset.params)


@pytest.fixture(scope="session")
def gait(walker, preset):
    fp = find_fixed_point(walker, np.array(preset.state))
    assert fp.success, fp.reason
    return fp


#: property-based cases run, by test family (filled by the hypothesis tests)
CASES: dict[str, int] = {}


def count_case(name: str) -> None:
    CASES[name] = CASES.get(name, 0) + 1


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    cases = CASES
    if cases:
        total = sum(cases.values())
        parts = ", ".join(f"{k}: {v}" for k, v in cases.items())
        terminalreporter.write_line(f"property-based cases run: {total} ({parts})")
