"""Every registered component in a short closed loop, and the conformance checks themselves.

Each surface, observer and controller runs 0.3 s on the paper arm and on the 7-DOF panda,
started on the trajectory (q0 = qd(0), v0 = qd'(0), no offset): finite signals, torques within
the limits, and a bounded error. Then the checks are shown to catch what a reviewer's broken
components did: a surface unguarded at ev = 0 (NaN torque from a start on the trajectory), a
kernel reading a row its spec does not declare, a parameter dropped from a kernel.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

import supertwist as st
from supertwist._math import sgn
from supertwist.control.registry import CONTROLLERS
from supertwist.params import KernelLayoutError, Param, Spec, num, odd_integer
from supertwist.plugins import load_plugin

from . import conformance

ROOT = Path(__file__).resolve().parents[1]
for _plugin in sorted((ROOT / "examples" / "extending").glob("*.py")):
    load_plugin(str(_plugin))

ROBOTS = ("paper", "panda")
#: the error a component in the NTSTC keeps within over the 0.3 s [rad]
NTSTC_BOUND = {"paper": 5e-3, "panda": 5e-3}
#: the observers whose L means what the NTSTC's derived bound means (|d'|): Levant's model-free
#: differentiator takes a bound on |q'''|, and with the HOSM observer's L it does not track
#: the panda (it stays finite and within the limits, which is all that is checked for it)
SAME_L = ("hosm", "hosm-adaptive", "filtering", "eso")


@pytest.fixture(scope="module", params=ROBOTS)
def scenario(request):
    name = request.param
    return name, st.load_scenario(name, conformance.on_trajectory(name))


@pytest.mark.parametrize("name", CONTROLLERS.names())
def test_every_controller_runs_a_closed_loop_from_the_trajectory(scenario, name):
    robot, sc = scenario
    r = conformance.closed_loop(sc, sc.make_controller(name))
    assert conformance.max_error(r) < 1.0, (robot, name, conformance.max_error(r))


@pytest.mark.parametrize("name", st.SURFACES.names())
def test_every_surface_tracks_in_the_ntstc_from_the_trajectory(scenario, name):
    robot, sc = scenario
    r = conformance.closed_loop(sc, sc.make_controller(None, surface={"type": name}))
    assert conformance.max_error(r) < NTSTC_BOUND[robot], (robot, name)


@pytest.mark.parametrize("name", st.OBSERVERS.names())
def test_every_observer_runs_in_the_ntstc_from_the_trajectory(scenario, name):
    robot, sc = scenario
    obs = {"type": name}
    if name in ("hosm", "hosm-adaptive", "levant", "filtering"):
        obs["L"] = sc.config["observer"]["L"]
    with warnings.catch_warnings():
        if name not in SAME_L:  # (Levant's with the HOSM observer's L runs away on the panda)
            warnings.simplefilter("ignore", st.RunawayWarning)
        r = conformance.closed_loop(sc, sc.make_controller(None, observer=obs))
    if name in SAME_L:
        assert conformance.max_error(r) < NTSTC_BOUND[robot], (robot, name)


# --------------------------------------------------------------------------- the checks caught
class UnguardedTerminal(st.Surface):
    """The non-singular terminal surface without its ``ev = 0`` guard: ``|ev|^r / |ev|`` is
    0/0 there, so a start on the trajectory gives a NaN torque (a reviewer's bug)."""

    kind = "unguarded-terminal"
    spec = Spec(
        Param("beta", num(0, open_lo=True), "gain", "", 2.5, row=True),
        Param("p", odd_integer(), "numerator", "", 5),
        Param("q", odd_integer(), "denominator", "", 3),
        rows=("ratio", "beta"),
    )

    def row_values(self):
        return {"ratio": self.p / self.q, "beta": self.beta}

    @staticmethod
    def kernel(e, ev, P, j):
        r, beta = P[0, j], P[1, j]
        a = abs(ev)
        ar = a**r
        return e + sgn(ev) * ar / beta, r * (ar / a) / beta, (beta / r) * sgn(ev) * (a * a / ar)


def test_the_zero_error_check_catches_an_unguarded_surface():
    with pytest.raises(AssertionError, match=r"non-finite .* at \(e, ev\) = \[\(0.0, 0.0\)"):
        conformance.check_surface_finite(UnguardedTerminal())
    conformance.check_surface_flow(UnguardedTerminal())  # (away from ev = 0 it is right)


def test_the_closed_loop_check_catches_an_unguarded_surface():
    """The arm starts at rest on a rest-to-rest reference, so ev = 0 exactly at the first
    period. With p/q = 7/5 the drift band (which replaces the drift near ev = 0 only for
    p/q > 3/2) does not mask the 0/0."""
    sc = st.load_scenario("paper", conformance.on_trajectory("paper"))
    ctrl = st.NTSTController(
        sc.robot, sc.control_period, st.HOSMObserver(sc.robot, sc.control_period),
        UnguardedTerminal(p=7, q=5),
    )  # fmt: skip
    with pytest.raises((st.SimulationError, st.NumericalError), match="non-finite"):
        conformance.closed_loop(sc, ctrl)


def test_a_kernel_reading_an_undeclared_row_fails_at_its_definition():
    with pytest.raises(KernelLayoutError, match=r"reads constant row 1, beyond the 1.*\['lam'\]"):

        class TwoRows(st.Surface):
            spec = Spec(Param("lam", num(0, open_lo=True), "bandwidth", "1/s", 5.0, row=True))

            @staticmethod
            def kernel(e, ev, P, j):
                return e + ev / P[0, j], 1.0 / P[0, j], P[1, j] * ev


def test_a_parameter_dropped_from_a_law_fails_at_its_definition():
    """A law that reads a row by name its spec no longer declares, or declares one it no
    longer reads: both are refused when the class is defined, before any run."""
    from supertwist.control.computed_torque import BASE_SPEC, ComputedTorqueController

    kp_only = BASE_SPEC.extend(Param("kp", num(0, open_lo=True), "", "", 1.0, row=True))
    R = kp_only.rows
    with pytest.raises(KernelLayoutError, match=r"reads the row 'kd' by name, which its spec"):

        class DroppedKd(ComputedTorqueController):
            spec = BASE_SPEC.extend(Param("kp", num(0, open_lo=True), "", "", 1.0, row=True))

            @staticmethod
            def law(X, j, e, ev, s, ds, drift, ad, h, hold, P):
                return ad - P[R.kp, j] * e - P[R.kd, j] * ev, s

    with pytest.raises(KernelLayoutError, match=r"declares the rows \['kd'\] that its kernel"):

        class UnreadKd(ComputedTorqueController):
            spec = BASE_SPEC.extend(
                Param("kp", num(0, open_lo=True), "", "", 1.0, row=True),
                Param("kd", num(0, open_lo=True), "", "", 1.0, row=True),
            )

            @staticmethod
            def law(X, j, e, ev, s, ds, drift, ad, h, hold, P):
                return ad - P[0, j] * e, s

    with pytest.raises(KernelLayoutError, match=r"must return \(u, s\)"):

        class OldStyle(ComputedTorqueController):
            spec = kp_only

            @staticmethod
            def law(X, j, e, ev, s, ds, drift, ad, h, hold, P):
                return ad - P[0, j] * e


def test_the_compiled_path_would_have_read_the_next_components_constants():
    """Why the layout is checked at definition: numba does not check bounds, so a row read past
    the law's constants reads whatever follows in memory (the reviewer's 0.15 rad error)."""
    from numba import njit

    K = np.array([[1.0], [2.0], [99.0]])  # a law's two rows, then another component's row
    PL = K[:2]

    @njit
    def read_row_2(P):
        return P[2, 0]

    assert read_row_2(PL) == 99.0
    with pytest.raises(IndexError):
        read_row_2.py_func(PL)
