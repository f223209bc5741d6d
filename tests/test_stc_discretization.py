"""The super-twisting law's implicit discretisation: its equations, no chattering, the keys."""

from __future__ import annotations

import numpy as np
import pytest

import supertwist as st
from supertwist.cli import main
from supertwist.control import make_controller
from supertwist.control.laws.ntstc import NTSTController
from supertwist.control.super_twisting import stc_implicit_step, stc_step

K1, K2 = 3.0, 5.5


def _sig(x, a):
    return np.sign(x) * np.abs(x) ** a


@pytest.mark.parametrize("rho", [0.5, 1.0 / 3.0, 0.4])
def test_implicit_step_satisfies_its_implicit_equations(rho):
    """s+ + h g (k1 sig(s+)^rho + h k2 sigma) = r, sigma in Sign(s+), w+ = w - h k2 sigma."""
    rng = np.random.default_rng(3)
    for _ in range(500):
        h = float(rng.choice([1e-4, 1e-3]))
        g = float(rng.choice([0.0, 1e-3, 0.3, 2.0]))
        r = rng.normal() * float(rng.choice([1e-12, 1e-8, 1e-5, 1e-2]))
        w = rng.normal() * float(rng.choice([0.0, 1e-3, 1.0]))
        hold = bool(rng.random() < 0.2)
        v, w1 = stc_implicit_step(r, w, K1, K2, rho, h, g, hold)
        s1 = _sig((w1 - v) / K1, 1.0 / rho)  # from v = -k1 sig(s+)^rho + w+
        sigma = (w - w1) / (h * K2)
        if hold:
            assert w1 == w and sigma == 0.0
        else:
            assert -1.0 - 1e-12 <= sigma <= 1.0 + 1e-12
            if s1 != 0.0:
                assert sigma == pytest.approx(np.sign(s1), abs=1e-9)
        residual = s1 + h * g * (K1 * _sig(s1, rho) + h * K2 * sigma) - r
        # (s+ and sigma read back from v and w+ lose digits to the cancellations w+ - v and
        # w - w+ when |w| >> k1 |s+|^rho, h k2)
        tol = 1e-7 * max(abs(r), abs(s1)) + 1e-12 * h * h * g * K2 + 1e-300
        assert abs(residual) <= tol


def test_implicit_step_at_h_zero_is_the_explicit_output():
    for s in (-0.3, -1e-9, 0.0, 2e-6, 0.7):
        for rho in (0.5, 1.0 / 3.0):
            v, w1 = stc_implicit_step(s, 0.2, K1, K2, rho, 0.0, 0.4, False)
            assert (v, w1) == pytest.approx(stc_step(s, 0.2, K1, K2, rho, 0.0, False), rel=1e-15)
            assert w1 == 0.2


@pytest.mark.parametrize("rho", [0.5, 1.0 / 3.0])
def test_implicit_law_reaches_s_zero_exactly_and_stops_switching(rho):
    """s' = v (zero-order hold, exact): the implicit scheme lands on s = 0 and stays there."""
    h, out = 1e-3, {}
    for implicit in (False, True):
        s, w, vs, ss = 0.05, 0.0, [], []
        for _ in range(3000):
            if implicit:
                v, w = stc_implicit_step(s + h * w, w, K1, K2, rho, h, 1.0, False)
            else:
                v, w = stc_step(s, w, K1, K2, rho, h, False)
            s += h * v
            vs.append(v)
            ss.append(s)
        out[implicit] = (np.abs(ss[-1000:]).max(), np.abs(np.diff(vs[-1000:])).sum())
    assert out[True] == (0.0, 0.0)
    assert out[False][0] > 1e-9 and out[False][1] > 1.0  # the explicit one keeps chattering


def _law_matrix(rho=1.0 / 3.0):
    """Rows k1, k2, rho, band, band drift (no band)."""
    return np.array([[K1], [K2], [rho], [0.0], [0.0]])


def _law(scheme):
    """The NTSTC's law composed with the explicit (0) or the implicit (1) super-twisting step."""
    return NTSTController.law_implicit if scheme else NTSTController.law


def test_ntstc_law_on_the_unperturbed_double_integrator():
    """e'' = u with the linear surface, e and ev advanced by Euler (so that the prediction of s
    is exact): the implicit law reaches s = 0 and its switching part v = u + drift stops."""
    surface = st.LinearSurface(lam=5.0)
    PS = surface.param_matrix(1)
    h, out = 1e-3, {}
    for scheme in (0.0, 1.0):
        P, X, law = _law_matrix(), np.zeros((1, 1)), _law(scheme)
        e, ev, us, ss = 0.1, 0.0, [], []
        for k in range(4000):
            s, ds, drift = type(surface).kernel(e, ev, PS, 0)
            u, _ = law(X, 0, e, ev, s, ds, drift, 0.0, h if k else 0.0, False, P)
            e, ev = e + h * ev, ev + h * u
            us.append(u + drift)
            ss.append(s)
        out[scheme] = (np.abs(ss[-1000:]).max(), np.abs(np.diff(us[-1000:])).sum())
    assert out[1.0][0] < 1e-15 and out[1.0][1] < 1e-9
    assert out[0.0][0] > 1e-7 and out[0.0][1] > 1.0


def test_ntstc_law_holds_w_when_told():
    X = np.array([[0.7]])
    for scheme in (0.0, 1.0):
        X[0, 0] = 0.7
        law = _law(scheme)
        law(X, 0, 0.1, 0.2, 0.3, 0.1, 0.5, 0.0, 1e-3, True, _law_matrix())
        assert X[0, 0] == 0.7
        law(X, 0, 0.1, 0.2, 0.3, 0.1, 0.5, 0.0, 0.0, False, _law_matrix())
        assert X[0, 0] == 0.7  # h = 0: the first update integrates nothing
        law(X, 0, 0.1, 0.2, 0.3, 0.1, 0.5, 0.0, 1e-3, False, _law_matrix())
        assert X[0, 0] == pytest.approx(0.7 - 1e-3 * K2)


def test_discretization_is_a_controller_key_and_a_bad_one_is_refused(tmp_path, capsys):
    sc = st.load_scenario("paper", ["duration=0.01", "controller.discretization='implicit'"])
    assert sc.controller.discretization == "implicit"
    assert sc.controller.law_kernel() is NTSTController.law_implicit  # (a compiled-in choice)
    paper = make_controller("ntstc-paper", sc.robot, 1e-4, sc.config)
    assert paper.discretization == "implicit"
    assert paper.law_kernel() is type(paper).law_implicit
    with pytest.raises(st.ConfigError, match="discretization.*'explicit' or 'implicit'"):
        st.load_scenario("paper", ["controller.discretization='trapezoidal'"])
    obs = st.HOSMObserver(sc.robot, 1e-4)
    with pytest.raises(st.ConfigError, match="'explicit' or 'implicit', got 'exact'"):
        NTSTController(sc.robot, 1e-4, obs, discretization="exact")
    key = "controller.discretization='implicit'"
    args = ["run", "paper", "--set", "duration=0.01", "--set", key]
    assert main([*args, "--no-figures", "--quiet", "--out", str(tmp_path)]) == 0
    assert 'discretization = "implicit"' in (tmp_path / "scenario.toml").read_text()
