#!/usr/bin/env bash
# Re-run every measurement of docs/robot_stack.md (but its sections "Health report and fault
# reactions" and "Setpoints that arrive online"), the metric tables and the control-period rows
# of docs/scenarios.md, and "Every built-in scenario on both engines" of docs/sim2sim.md, in
# order, one job at a time.
#
#     benchmarks/remeasure_docs.sh                 (PY defaults to .venv/bin/python)
#     PY="env PYTHONPATH=$PWD/src /path/to/python" benchmarks/remeasure_docs.sh
#
# Run it from the repository's root. Tables between <!-- name:start --> / <!-- name:end -->
# markers are rewritten in place (--write); the steps marked HAND print what has to be copied
# into the page by hand. The prose around every table quotes its numbers: read `git diff docs/`
# afterwards and bring the prose along. About 4 minutes here (2 shared cores).
set -e -o pipefail
PY=${PY:-$PWD/.venv/bin/python}
RUN="nice -n 10 $PY"
OUT=${OUT:-/tmp/remeasure_docs}
mkdir -p "$OUT"

# docs/robot_stack.md: "Encoders, rates and the observer's discretisation" (explicit against
# implicit observer), "The super-twisting law's discretisation and the filtering
# differentiator" (the options side by side), "Gains for the control period" (the period
# table), "1 kHz with 16-bit encoders on every arm" (the per-scenario table and the margin and
# blend study): rewritten between their markers.
$RUN benchmarks/doc_tables.py --write observer-discretization law-discretization period \
    enc16 enc16-study | tee "$OUT/doc_tables.txt"

# HAND: the so100 example in "Gains for the control period" (estimate, rms).
$RUN benchmarks/doc_tables.py period-check | tee "$OUT/period_check.txt"

# HAND: the two transcripts in "Gains for the control period" (the refused period, and
# check-gains' FAIL line with its binding corner); both commands exit non-zero by design.
$RUN -m supertwist.cli run panda --no-figures --set control_period=0.01 \
    >"$OUT/refused_period.txt" 2>&1 || true
$RUN -m supertwist.cli check-gains panda --set controller.C=5.0 \
    >"$OUT/check_gains.txt" 2>&1 || true

# HAND: the implicit law on panda, isolated (compensation, observer, blend, rotor inertia),
# quoted in the prose under the law table.
(cd benchmarks && $RUN -c "
from doc_tables import run
L = \"controller.discretization='implicit'\"
H = [\"observer.type='hosm'\", \"observer.L='auto'\"]
A = ['robot.armature=0', 'uncertainty.armature=[0, 0]']
for sets in ([], [L], [L, 'controller.compensation=true'], ['controller.compensation=true'],
             [L, *H], H, [L, 'blend_time=0'], ['blend_time=0'], [L, *A], A):
    x = run('panda', sets)
    print(sets, f\"{x['rms']:.2e} {x['tv']:.0f} {x['status']} {x['health']}\", flush=True)
") | tee "$OUT/implicit_law_isolation.txt"

# docs/robot_stack.md, "Actuator lag and delay": rewritten between its markers.
$RUN benchmarks/plant_engines.py --actuator --write | tee "$OUT/actuator.txt"

# HAND: the margin at 5 and 12 periods of delay, quoted under the actuator table.
(cd benchmarks && $RUN -c "
from doc_tables import run
for d in (5, 12):
    for m in (1.5, 3):
        sets = [f'plant.actuator_delay={d}', f'gains.margin={m}']
        xs = [run('panda-enc16', [*sets, f'sensor.seed={k}'])['rms'] for k in (0, 1)]
        print(f'delay {d} margin {m}: seeds 0-1 ' + ' '.join(f'{x:.2e}' for x in xs), flush=True)
") | tee "$OUT/delay_margin.txt"

# HAND: docs/robot_stack.md, "A missed sample" (timing: compare with the table; replace it only
# when the difference is beyond the shared host's noise).
$RUN benchmarks/clock_gaps.py paper panda | tee "$OUT/clock_gaps.txt"

# docs/scenarios.md, "Metrics of the n-DOF runs": rewritten between its markers. HAND: the
# derived L of panda and ur5 in "Control period" and the b_min values under "The control acts
# through the true plant" come from these tables' "Derived:" lines.
$RUN benchmarks/scenario_tables.py --write | tee "$OUT/scenario_tables.txt"

# HAND: the z1 and kinova rows of "Control period" at their other period (per-joint rms, peak
# torque over the effort limit, health).
(cd benchmarks && $RUN -c "
import numpy as np, supertwist as st
for name, dt in (('z1', '1e-3'), ('kinova', '5e-4')):
    sc = st.load_scenario(name, [f'control_period={dt}'])
    r = st.simulate(sc)
    m = st.compute_metrics(r)
    peak = np.abs(r.tau).max(axis=0) / sc.robot.effort_limits
    print(name, dt, 'rms', ' '.join(f'{v:.2e}' for v in m.rms_error), 'peak/limit',
          ' '.join(f'{v:.2f}' for v in peak), sc.controller.health.status, flush=True)
") | tee "$OUT/other_periods.txt"

# HAND: the paper scenario with the recipe's gains ("Gains derived from the model": the rms in
# the output, C, L and beta in the resolved scenario.toml's [gains.derived]).
$RUN -m supertwist.cli run paper --no-figures --out "$OUT/paper-auto" \
    --set 'observer.L="auto"' --set 'controller.C="auto"' --set 'surface.beta="auto"' \
    | tee "$OUT/paper_auto.txt"

# docs/sim2sim.md, "Every built-in scenario on both engines": rewritten between its markers.
$RUN benchmarks/plant_engines.py --scenarios --write | tee "$OUT/plant_engines_scenarios.txt"
# ... and the panda-enc16 isolation table under it: rewritten between its markers.
$RUN benchmarks/plant_engines.py --isolate --write | tee "$OUT/plant_engines_isolate.txt"
# HAND: what separates the engines' runs with an ideal sensor (the prose under that table).
$RUN benchmarks/plant_engines.py --amplify | tee "$OUT/plant_engines_amplify.txt"

echo "done: outputs in $OUT; now read git diff docs/ and bring the prose along"
