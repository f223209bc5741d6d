"""The panda scenarios on a plant with rotor inertia and joint damping that no URDF carries.

The true plant has Pinocchio's ``model.armature`` = 0.1 kg m^2 and viscous damping 1 N m s/rad
on every joint (``[plant] armature``, ``damping``), integrated with RK4 at 1e-4 s (10 substeps
per 1 ms period); the controller is the scenario's as shipped (its nominal rotor inertia is the
centre of the declared 0-0.1 kg m^2, not the plant's value) and sees the measurement only
through its public ``update``.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import supertwist as st
from supertwist.sim.joint_model import JointModel
from supertwist.sim.plant import Plant
from supertwist.sim.sensor import Sensor

ROTOR = ["plant.armature=0.1", "plant.damping=1.0", "plant_substeps=10"]
ENC16 = 2 * np.pi / 2**16  # (rad: one count of a 16-bit-per-revolution encoder)


def _rotor_loop(name: str, sensor: Sensor | None = None, T: float = 5.0):
    """(worst-joint rms over the second half [rad], the controller, the torques)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # (the feasibility note of a 5 s run)
        sc = st.load_scenario(name, [*ROTOR, f"duration={T}"])
    assert np.allclose(sc.plant.model.armature, 0.1)
    assert not np.allclose(sc.robot.model.armature, 0.1)  # (the controller does not know it)
    ctrl = sc.make_controller()
    dist = sc.disturbance

    def disturbance(t, q, v):  # (evaluated at each RK4 stage)
        return dist(t, q, v)

    plant = Plant(sc.plant, disturbance, joints=JointModel(sc.plant, 1.0, 0.0))
    plant.set_state(np.array(sc.q0, float), np.array(sc.v0, float))
    sense = sc.sensor if sensor is None else sensor
    sense.reset()
    dt, sub = sc.control_period, 10
    n = int(round(T / dt))
    err, taus = np.zeros((n, sc.robot.dof)), np.zeros((n, sc.robot.dof))
    ctrl.reset(0.0, sense(plant.q.copy()))
    for k in range(n):
        t = k * dt
        qd, vd, ad = sc.trajectory(t)
        tau = ctrl.update(t, sense(plant.q.copy()), qd, vd, ad)
        err[k], taus[k] = plant.q - qd, tau
        plant.hold(tau)
        for i in range(sub):
            assert plant.step(t + i * dt / sub, dt / sub), f"the plant ran away at t = {t}"
    assert np.isfinite(taus).all()
    assert (np.abs(taus) <= sc.robot.effort_limits + 1e-9).all()
    half = err[n // 2 :]
    return float(np.sqrt((half**2).mean(axis=0)).max()), ctrl, taus


@pytest.mark.slow
def test_panda_with_an_ideal_sensor_tracks_the_rotor_plant_within_1e_4():
    rms, ctrl, _ = _rotor_loop("panda")
    assert rms <= 1e-4, rms
    assert ctrl.fault_log == []


@pytest.mark.slow
def test_panda_with_a_16_bit_encoder_it_does_not_declare_latches_no_fault():
    """The controller assumes an exact sensor; a stale-looking sample may be replaced by the
    prediction for a period or two, but nothing latches and no reaction stays on."""
    rms, ctrl, _ = _rotor_loop("panda", Sensor(resolution=ENC16))
    assert all(e["end"] is not None and e["end"] - e["start"] <= 0.01 for e in ctrl.fault_log)
    assert ctrl.health.reaction == "none"
    assert rms <= 2e-3, rms


@pytest.mark.slow
def test_panda_enc16_tracks_the_rotor_plant_within_1e_3():
    rms, ctrl, _ = _rotor_loop("panda-enc16")
    assert rms <= 1e-3, rms
    assert ctrl.fault_log == []
