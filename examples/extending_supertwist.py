"""Extending supertwist: new surfaces, a new observer and a new controller, one file each.

The files in ``examples/extending/`` each define one component (its parameters declared once,
in a spec) and register it with one decorator line; one of the surfaces has state. Loaded as
plugins, they work from Python, from TOML / ``--set`` and from the command line (``supertwist
--plugin FILE run ...``), on the same compiled path as the built-in components. This script
loads them, runs the paper scenario with each, checks the runs, and compares the cost of one
``update`` with the built-in components' (the ratio should be ~1).

Run:  python examples/extending_supertwist.py [--duration SECONDS]
"""

from __future__ import annotations

import argparse
import sys
import timeit
from pathlib import Path

import numpy as np

import supertwist as st
from supertwist.plugins import load_plugin

HERE = Path(__file__).resolve().parent / "extending"
PLUGINS = [str(HERE / f) for f in ("real_exponent_surface.py", "pi_surface.py",
                                    "extended_state_observer.py", "pid_controller.py")]  # fmt: skip


def update_cost(ctrl: st.Controller, sc: st.Scenario, n: int = 20000) -> float:
    """Median of 3 timings of one ``update`` [us], the measurement moving along the trajectory.

    (A constant measurement would be a stuck encoder: the health checks would report a fault.)
    """
    dt = sc.control_period
    Q, V, A = sc.trajectory.sample(dt * np.arange(3 * n + 1))
    ctrl.reset(0.0, Q[0])
    ctrl.update(0.0, Q[0], Q[0], V[0], A[0])
    k = [0]

    def one() -> None:
        k[0] += 1
        i = k[0]
        ctrl.update(i * dt, Q[i], Q[i], V[i], A[i])

    return float(np.median([timeit.timeit(one, number=n) / n * 1e6 for _ in range(3)]))


def rms_second_half(r: st.SimResult) -> np.ndarray:
    """Rms tracking error over the second half of the run [rad], per joint."""
    half = r.t >= 0.5 * r.t[-1]
    return np.sqrt(np.mean((r.q - r.q_des)[half] ** 2, axis=0))


def main(argv: list[str] | None = None) -> int:
    """Run the three new components; 0 when every check passes."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=4.0, help="run length [s]")
    args = ap.parse_args(argv)
    for p in PLUGINS:
        load_plugin(p)  # each registers its component (one decorator line in the file)
    dur = f"duration={args.duration}"
    runs = {  # TOML-style overrides, exactly as `supertwist run paper --set ...` takes them
        "ntstc (built-in)": [dur],
        "ntstc + real-exponent surface, r = 3/2": [dur, "surface.type='real-exponent-terminal'",
                                                   "surface.r=1.5"],
        "ntstc + PI surface (with state)": [dur, "surface.type='pi'", "surface.ki=5.0"],
        "ntstc + ESO observer": [dur, "observer.type='eso'", "observer.w0=150.0"],
        "ctc-pid + HOSM observer": [dur, "controller_type='ctc-pid'"],
    }  # fmt: skip
    ok = True
    scenarios = {label: st.load_scenario("paper", over) for label, over in runs.items()}
    for label, sc in scenarios.items():
        r = st.simulate(sc)
        rms = rms_second_half(r)
        good = bool(np.isfinite(r.q).all() and (rms < 0.05).all())
        ok &= good
        print(f"{label:42s} rms [rad] {rms[0]:.2e} {rms[1]:.2e}{'' if good else '  FAIL'}")
    # interleaved rounds, so that a busy machine slows every component alike
    samples: dict[str, list[float]] = {label: [] for label in scenarios}
    for _ in range(3):
        for label, sc in scenarios.items():
            samples[label].append(update_cost(sc.make_controller(), sc, 5000))
    costs = {label: float(np.median(v)) for label, v in samples.items()}
    print("update [us]: " + ", ".join(f"{k}: {v:.2f}" for k, v in costs.items()))
    base = costs["ntstc (built-in)"]
    print("update cost / built-in ntstc: " + ", ".join(
        f"{k.split(' ', 1)[1] if k.startswith('ntstc +') else k}: {v / base:.2f}"
        for k, v in costs.items() if k != "ntstc (built-in)"))  # fmt: skip
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
