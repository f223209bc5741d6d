"""The built-in n-DOF scenarios meet issue 6's bar over their full duration."""

from __future__ import annotations

import numpy as np
import pytest

import supertwist as st


@pytest.mark.parametrize("name", ["panda", "ur5", "kinova", "z1"])
def test_ndof_scenario_tracks_within_limits(name):
    sc = st.load_scenario(name)
    r = st.simulate(sc)
    m = st.compute_metrics(r)
    assert r.dof == sc.robot.dof >= 6
    assert max(m.rms_error) <= 1e-2, m.rms_error
    assert all(t is not None for t in m.convergence_time), m.convergence_time
    limits = sc.robot.effort_limits
    assert np.all(np.isfinite(limits))
    assert np.all(np.abs(r.tau) <= limits + 1e-9), np.abs(r.tau).max(axis=0) / limits
    # the plant differs from the nominal model (the test is not of a perfect model)
    q = sc.robot.reference_posture
    assert not np.allclose(sc.plant.mass_matrix(q), sc.robot.mass_matrix(q))
