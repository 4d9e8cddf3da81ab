"""The generated equations: reproducible from the script, derivatives right."""

import subprocess
import sys

import numpy as np
import pytest

from passivewalk.model import _generated as G
from passivewalk.model import dynamics as D
from passivewalk.model import impact as IM
from conftest import ROOT


@pytest.mark.slow
def test_committed_code_is_what_the_script_generates(tmp_path):
    out = tmp_path / "gen.py"
    subprocess.run([sys.executable, str(ROOT / "scripts" / "derive_equations.py"),
                    "--output", str(out)], check=True, capture_output=True, timeout=300)
    committed = (ROOT / "src" / "passivewalk" / "model" / "_generated.py").read_text()
    assert out.read_text() == committed, "run: python scripts/derive_equations.py"


def _random_states(n, seed=1):
    rng = np.random.default_rng(seed)
    base = np.array([0.1, -0.01, -0.16, 3.44, -0.13, -0.02, 0.47, -0.39])
    return base + rng.normal(scale=[0.3, 0.2, 0.3, 0.3, 0.5, 0.5, 0.5, 0.5], size=(n, 8))


def _feet(p, foot):
    """p with the foot shape changed: disc (as given), torus, sphere or point feet."""
    q = p.copy()
    q[2], q[3] = {"disc": (p[2], p[3]), "torus": (0.09, 0.05), "sphere": (0.0, 0.1),
                  "point": (0.0, 0.0)}[foot]
    return q


@pytest.mark.parametrize("foot", ["disc", "torus", "sphere", "point"])
@pytest.mark.parametrize("k", range(3))
def test_eom_derivatives_match_complex_step_of_generated_eom(p, k, foot):
    """Forward-mode derivatives (generated) against complex steps of the generated eom
    itself, run as plain Python on complex arrays; finite for every foot shape."""
    p = _feet(p, foot)
    x = _random_states(5)[k]
    q, u = x[:4], x[4:]
    M, F = np.empty((4, 4)), np.empty(4)
    dM, dFq, dFu = np.empty((4, 4, 4)), np.empty((4, 4)), np.empty((4, 4))
    G.eom_derivatives(q, u, p, M, F, dM, dFq, dFu)
    assert all(np.all(np.isfinite(a)) for a in (M, F, dM, dFq, dFu))
    M0, F0 = np.empty((4, 4)), np.empty(4)
    G.eom(q, u, p, M0, F0)
    np.testing.assert_allclose(M, M0, rtol=0, atol=1e-14)
    np.testing.assert_allclose(F, F0, rtol=0, atol=1e-14)
    hcs = 1e-30
    for j in range(4):
        for which in ("q", "u"):
            qc, uc = q.astype(complex), u.astype(complex)
            (qc if which == "q" else uc)[j] += 1j * hcs
            Mc, Fc = np.empty((4, 4), complex), np.empty(4, complex)
            G.eom(qc, uc, p, Mc, Fc)
            if which == "q":
                np.testing.assert_allclose(dM[j], Mc.imag / hcs, rtol=1e-12, atol=1e-13)
                np.testing.assert_allclose(dFq[j], Fc.imag / hcs, rtol=1e-12, atol=1e-13)
            else:
                assert np.all(Mc.imag == 0)  # M does not depend on u
                np.testing.assert_allclose(dFu[j], Fc.imag / hcs, rtol=1e-12, atol=1e-13)


@pytest.mark.parametrize("foot", ["disc", "torus", "sphere"])
def test_state_jacobian_matches_central_differences(p, foot):
    """Compiled Df against central differences of the compiled rhs (a different route)."""
    p = _feet(p, foot)
    for x in _random_states(3, seed=7):
        f, Df = np.empty(8), np.empty((8, 8))
        D.state_jacobian(x, p, f, Df)
        np.testing.assert_allclose(f, D.rhs_py(x, p), rtol=1e-13, atol=1e-13)
        h = 1e-6
        Dfd = np.empty((8, 8))
        for j in range(8):
            e = np.zeros(8)
            e[j] = h
            Dfd[:, j] = (D.rhs_py(x + e, p) - D.rhs_py(x - e, p)) / (2 * h)
        np.testing.assert_allclose(Df, Dfd, rtol=1e-6, atol=1e-7)
        Dcs = np.empty((8, 8))
        D.state_jacobian_cs(x, p, Dcs)
        np.testing.assert_allclose(Df, Dcs, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("foot", ["disc", "torus", "sphere", "point"])
def test_swing_height_rate_is_time_derivative(p, foot):
    p = _feet(p, foot)
    for x in _random_states(3, seed=3):
        out = np.empty(1)
        G.swing_height_rate(x[:4], x[4:], p, out)
        h = 1e-6

        def hq(q):
            o = np.empty(1)
            G.swing_height(q, p, o)
            return o[0]
        fd = (hq(x[:4] + h * x[4:]) - hq(x[:4] - h * x[4:])) / (2 * h)
        assert out[0] == pytest.approx(fd, abs=1e-9)


def test_heading_invariance_of_the_yaw_frame_equations(p):
    """M, F and the impact matrices are written in the yaw frame (derived at phi = 0):
    M and K do not depend on the heading phi at all, and F only through gravity's
    downhill component, so on a level slope (alpha = 0) none of them does."""
    x = _random_states(1, seed=11)[0]
    pl = p.copy()
    pl[0] = 0.0
    out = []
    for phi in (0.0, 0.7, -2.0):
        q = x[:4].copy()
        q[0] = phi
        M, F, K1, K2 = np.empty((4, 4)), np.empty(4), np.empty((4, 4)), np.empty((4, 4))
        G.eom(q, x[4:], pl, M, F)
        G.impact_pre(q, p, K1)
        G.impact_post(q, p, K2)
        out.append((M, F, K1, K2))
    for o in out[1:]:
        for a, b in zip(o, out[0]):
            np.testing.assert_array_equal(a, b)


def _impact_map_py(x, p):
    """The impact map as plain Python on the generated code (float or complex x)."""
    q, u = x[:4], x[4:]
    qn = np.array([-q[0], -q[1], q[2] + q[3] - np.pi, 2 * np.pi - q[3]])
    Kpre, Kpost = np.empty((4, 4), x.dtype), np.empty((4, 4), x.dtype)
    G.impact_pre(q, p, Kpre)
    G.impact_post(qn, p, Kpost)
    b = (Kpre @ u) * np.array([-1.0, 1.0, -1.0, 1.0])
    return np.concatenate([qn, np.linalg.solve(Kpost, b)])


@pytest.mark.parametrize("foot", ["disc", "torus", "sphere", "point"])
def test_impact_derivatives_match_complex_step(p, foot):
    """Generated dK of both momentum matrices against complex steps of the generated
    K (plain Python); the compiled impact Jacobian built from them against complex
    steps of the impact map and against central differences of the compiled map."""
    p = _feet(p, foot)
    hcs = 1e-30
    for x in _random_states(2, seed=5):
        for plain, deriv in ((G.impact_pre, G.impact_pre_derivatives),
                             (G.impact_post, G.impact_post_derivatives)):
            K, dK, K0 = np.empty((4, 4)), np.empty((4, 4, 4)), np.empty((4, 4))
            deriv(x[:4], p, K, dK)
            plain(x[:4], p, K0)
            np.testing.assert_array_equal(K, K0)
            for j in range(4):
                qc = x[:4].astype(complex)
                qc[j] += 1j * hcs
                Kc = np.empty((4, 4), complex)
                plain(qc, p, Kc)
                np.testing.assert_allclose(dK[j], Kc.imag / hcs, rtol=1e-12, atol=1e-13)
        J = np.empty((8, 8))
        IM.impact_jacobian(x, p, J)
        Jcs = np.empty((8, 8))
        for j in range(8):
            xc = x.astype(complex)
            xc[j] += 1j * hcs
            Jcs[:, j] = _impact_map_py(xc, p).imag / hcs
        np.testing.assert_allclose(J, Jcs, rtol=1e-11, atol=1e-11)
        h = 1e-6
        Jfd = np.empty((8, 8))
        for j in range(8):
            e = np.zeros(8)
            e[j] = h
            yp, ym = np.empty(8), np.empty(8)
            IM.impact_map(x + e, p, yp)
            IM.impact_map(x - e, p, ym)
            Jfd[:, j] = (yp - ym) / (2 * h)
        np.testing.assert_allclose(J, Jfd, rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("foot", ["disc", "torus", "sphere", "point"])
def test_swing_height_gradient_matches_complex_step(p, foot):
    p = _feet(p, foot)
    for x in _random_states(3, seed=9):
        g = np.empty(8)
        D.foot_height_gradient(x, p, g)
        assert np.all(g[4:] == 0)
        for j in range(4):
            qc = x[:4].astype(complex)
            qc[j] += 1e-30j
            out = np.empty(1, complex)
            G.swing_height(qc, p, out)
            assert g[j] == pytest.approx(out[0].imag / 1e-30, rel=1e-12, abs=1e-14)


def test_dop853_tableau_is_scipys_and_reproducible(tmp_path):
    """The integrator's copy of the DOP853 coefficients: regenerated by its script, and
    equal to scipy's bit for bit."""
    from scipy.integrate._ivp import dop853_coefficients as dc

    from passivewalk.solvers import _dop853 as T
    out = tmp_path / "t.py"
    subprocess.run([sys.executable, str(ROOT / "scripts" / "dop853_tableau.py"),
                    "--output", str(out)], check=True, capture_output=True, timeout=120)
    assert out.read_text() == (ROOT / "src" / "passivewalk" / "solvers" / "_dop853.py").read_text()
    for name in ("A", "B", "C", "E3", "E5", "D"):
        a, b = getattr(T, name), np.asarray(getattr(dc, name), dtype=np.float64)
        assert a.shape == b.shape and a.dtype == np.float64, name
        assert np.array_equal(a, b), name
    assert (T.N_STAGES, T.N_STAGES_EXTENDED, T.INTERPOLATOR_POWER) == \
        (dc.N_STAGES, dc.N_STAGES_EXTENDED, dc.INTERPOLATOR_POWER)


def test_generated_functions_document_themselves():
    for name in ("eom", "eom_derivatives", "swing_height", "swing_height_rate",
                 "swing_height_gradient", "impact_pre", "impact_post",
                 "impact_pre_derivatives", "impact_post_derivatives",
                 "contact_force", "energy", "points", "velocities", "frames"):
        doc = getattr(G, name).__doc__
        assert doc and "PARAM_NAMES" in doc, name
