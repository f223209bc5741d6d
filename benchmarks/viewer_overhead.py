"""LiveView overhead on a fake fixed-step loop (one forward-dynamics call per step).

Times N steps of dt = 1e-4 s on the paper arm with and without ``live.update`` at the display
rate (30 Hz of simulated time: one update every round(1/(30 dt)) = 333 steps), for LiveView's
default background sender and for ``background=False`` (sent inside update()). Runs each
variant ``--repeat`` times, interleaved, and reports the best of each.

    .venv/bin/python benchmarks/viewer_overhead.py [--steps 10000] [--robot paper_2dof]
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np

import supertwist as st
from supertwist.viz import LiveView


def loop(robot: st.Robot, steps: int, dt: float, live: LiveView | None) -> float:
    n = robot.dof
    q = robot.reference_posture.copy()
    v = np.zeros(n)
    tau = np.zeros(n)
    every = live.steps_per_update(dt) if live is not None else 0
    t0 = time.perf_counter()
    for k in range(steps):
        a = robot.forward_dynamics(q, v, tau)
        v = v + dt * a
        q = q + dt * v
        if live is not None and k % every == 0:
            live.update(k * dt, q, q)
    return time.perf_counter() - t0


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=10_000)
    p.add_argument("--dt", type=float, default=1e-4)
    p.add_argument("--rate", type=float, default=30.0)
    p.add_argument("--robot", default="paper_2dof")
    p.add_argument("--repeat", type=int, default=5)
    args = p.parse_args()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        robot = st.load_robot(args.robot, gravity=9.8)
    bare: list[float] = []
    rows = []
    for background in (True, False):
        with LiveView(robot, rate_hz=args.rate, port=0, background=background) as live:
            every = live.steps_per_update(args.dt)
            loop(robot, 1000, args.dt, live)  # warm-up
            live.flush()
            viewed = []
            frames0, sent0 = live.frames, live.sent
            for _ in range(args.repeat):
                bare.append(loop(robot, args.steps, args.dt, None))
                viewed.append(loop(robot, args.steps, args.dt, live))
            live.flush()
            sent = (live.sent - sent0) / (live.frames - frames0)
            drawn_hz = (live.sent - sent0) / sum(viewed)
            t0 = time.perf_counter()
            for _ in range(100):
                live.update(0.0, robot.reference_posture, robot.reference_posture)
                live.flush()
            per_update = (time.perf_counter() - t0) / 100
        rows.append((background, min(viewed), sent, drawn_hz, per_update))
    b = min(bare)
    updates = -(-args.steps // every)
    print(f"robot {args.robot}, {args.steps} steps of dt={args.dt:g} s, update every {every} steps")
    print(
        f"  without LiveView:                  {b * 1e3:8.2f} ms  "
        f"({b / args.steps * 1e6:.2f} us/step)"
    )
    for background, w, sent, drawn_hz, _ in rows:
        mode = "background sender" if background else "background=False "
        print(
            f"  with LiveView, {mode}: {w * 1e3:8.2f} ms  ({w / args.steps * 1e6:.2f} us/step), "
            f"overhead {(w / b - 1) * 100:5.1f} %; {sent:.0%} of {updates} updates drawn "
            f"({drawn_hz:.0f} frames per wall-clock second)"
        )
    print(f"  one pose sent to the server (robot + ghost): {rows[-1][4] * 1e3:.2f} ms")


if __name__ == "__main__":
    main()
