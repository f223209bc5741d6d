"""``st.sweep``: Monte Carlo draws of an uncertain plant, every controller on every draw.

The scenario is loaded once here (with ``overrides``; ``"auto"`` gains are derived for the
nominal design, then fixed), its resolved configuration becomes the sweep's base
(``DIR/scenario.toml``) and each draw overrides some of its keys (:mod:`.draws`). The tasks
(:mod:`.execute`) rebuild each draw from that configuration on the workers; their rows stream
into Parquet parts (:mod:`.store`); the summary and figures come at the end (:mod:`.summary`,
:mod:`.figures`).
"""

from __future__ import annotations

import math
import os
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import numpy as np
import tomli_w

from ..control.registry import CONTROLLERS
from ..errors import ConfigError, SupertwistError
from ..run import prepare_output
from ..scenarios.build import Scenario, build_scenario, load_scenario
from ..scenarios.config import load_config
from .box import derive_base, symbolic_start
from .draws import Draw, VarySpec, draw_config, make_draw, parse_vary
from .execute import SCHEDULER_TIMEOUT, check_scheduler, chunked, cluster_client, run_tasks
from .store import (
    PartScan,
    check_manifest,
    identity,
    reject_parts,
    scan_parts,
    schema,
    write_manifest,
    write_part,
    write_table,
)
from .task import WorkItem

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = ["SweepResult", "check_names", "sweep"]


@dataclass
class SweepResult:
    """What :func:`sweep` wrote.

    Attributes:
        directory: the output directory.
        table: ``draws.parquet`` as a ``pyarrow.Table``.
        summary: ``summary.json`` as a dict.
        computed: (draw, controller) pairs computed by this call (the rest were resumed).
        files: the files written.
        wall_time_s: wall time of the call [s].
        rejected: parts that failed their checks (corrupt, truncated), moved to
            ``DIR/rejected/``; their runs were computed again.
    """

    directory: Path
    table: Any
    summary: dict[str, Any]
    computed: int
    files: list[Path] = field(default_factory=list)
    wall_time_s: float = float("nan")
    rejected: list[Path] = field(default_factory=list)


def check_names(names: Sequence[str]) -> list[str]:
    """Controller names, validated against the registry.

    Raises:
        ConfigError: none given, an unknown name (listing the valid ones) or a duplicate.
    """
    names = [str(x).strip() for x in names if str(x).strip()]
    unknown = [x for x in names if x not in CONTROLLERS]
    if not names or unknown:
        raise ConfigError(
            f"unknown or no controller(s) {', '.join(map(repr, unknown))}; valid: "
            f"{', '.join(sorted(CONTROLLERS))}"
        )
    if len(set(names)) < len(names):
        raise ConfigError(f"controller listed twice in {names}")
    return names


def _base(
    scenario: str | Path, overrides: Any, specs: list[VarySpec], derive: bool
) -> tuple[Scenario, dict[str, Any], str, str, dict[str, Any]]:
    """The base: the nominal scenario, its resolved configuration, label and gains record.

    The configuration is as read back from TOML; the record is ``sweep.json``'s ``gains``.
    With ``derive``, the ``"auto"`` gains are derived for the box the draws span
    (:func:`.box.derive_base`); with ``initial.q0_offset`` varied, the start stays symbolic
    (:func:`.box.symbolic_start`).
    """
    record: dict[str, Any] = {"derive": False}
    if derive:
        sc, record = derive_base(scenario, overrides, specs)
    else:
        sc = load_scenario(scenario, overrides)
    base = tomllib.loads(sc.to_toml())
    raw, _ = load_config(scenario, overrides)
    symbolic_start(base, raw, specs)
    text = tomli_w.dumps(base)
    for key, table in (("C", "controller"), ("L", "observer"), ("beta", "surface")):
        if key in base.get(table, {}):
            record[key] = base[table][key]
    return sc, base, text, str(scenario), record


def _draws(
    base: dict[str, Any], specs: list[VarySpec], seed: int, n_draws: int, n: int, label: str
) -> list[Draw]:
    """Every draw; the first is built here so that a bad key fails before any task starts."""
    draws = [make_draw(base, specs, seed, i, n) for i in range(n_draws)]
    if draws:
        build_scenario(draw_config(base, draws[0].overrides), label)
    return draws


#: the most draws one sweep takes (each is built up front: about 1 KB and 0.1 ms)
MAX_DRAWS = 1_000_000


def _check_args(
    draws: Any, seed: Any, workers: Any, chunk: Any, scheduler: Any, scheduler_timeout: Any
) -> str | None:
    """The scheduler's address; ConfigError unless every argument is in range.

    The counts must be integers (what the command line gives), the timeout > 0 [s].

    At most 4 worker processes per core: each runs one draw at a time on its core, so more only
    compete for the CPU (and each holds its own compiled kernels, about 150 MB).
    """
    most_workers = 4 * (os.cpu_count() or 1)
    checks = [("--draws", draws, 1, MAX_DRAWS), ("--seed", seed, 0, None)]
    checks += [("--workers", workers, 0, most_workers)] if workers is not None else []
    checks += [("--chunk", chunk, 1, None)] if chunk is not None else []
    for flag, value, low, high in checks:
        if isinstance(value, bool) or not isinstance(value, int | np.integer):
            raise ConfigError(f"{flag} must be an integer, got {value!r}")
        if value < low or (high is not None and value > high):
            rng = f">= {low}" if high is None else f"in {low}..{high}"
            raise ConfigError(f"{flag} must be {rng}, got {value}")
    if not (isinstance(scheduler_timeout, int | float) and 0 < scheduler_timeout < math.inf):
        raise ConfigError(f"--scheduler-timeout must be > 0 [s], got {scheduler_timeout!r}")
    return None if scheduler is None else check_scheduler(scheduler)


def sweep(
    scenario: str | Path,
    draws: int,
    vary: Sequence[str | VarySpec] = (),
    controllers: Sequence[str] | None = None,
    *,
    seed: int = 0,
    out: str | Path | None = None,
    overrides: list[str] | dict[str, Any] | None = None,
    scheduler: str | None = None,
    workers: int | None = None,
    chunk: int | None = None,
    figures: bool = True,
    progress: bool = True,
    stream: TextIO | None = None,
    scheduler_timeout: float = SCHEDULER_TIMEOUT,
    derive_gains: bool = False,
) -> SweepResult:
    """Run ``controllers`` on ``draws`` random plants of ``scenario``; table, summary, figures.

    Args:
        scenario: built-in name or TOML path.
        draws: number of draws (1 to :data:`MAX_DRAWS`).
        vary: ``KEY=LOW:HIGH`` specifications (:mod:`supertwist.sweeps.draws`).
        controllers: registered names (default: the scenario's ``controller_type``).
        seed: the sweep's seed (>= 0); draw ``i``'s seed derives from it alone.
        out: output directory (default ``results/sweep-<scenario>``; the same call resumes).
        overrides: ``--set`` overrides of the scenario, applied before the gains are derived.
        scheduler: address of an existing Dask scheduler (default: an embedded LocalCluster).
        workers: LocalCluster worker processes (default one per core; 0: inline, no Dask).
        chunk: draws per task (default: about 8 tasks per worker, at most 16 draws).
        figures: draw the figures.
        progress: a tqdm bar on ``stream``.
        stream: where the bar and messages go (default stderr).
        scheduler_timeout: deadline to connect to ``scheduler`` and for its first worker [s].
        derive_gains: the ``"auto"`` gains for the box ``vary`` spans (:mod:`.box`; sweep.json).

    Returns:
        The :class:`SweepResult`.

    Raises:
        ConfigError: bad arguments, ``out`` holds another sweep, no usable ``scheduler``.
        SupertwistError: tasks failed (what finished is saved; rerun to resume).
    """
    t0 = time.perf_counter()
    scheduler = _check_args(draws, seed, workers, chunk, scheduler, scheduler_timeout)
    specs = parse_vary(vary)
    sc, base, text, label, gains = _base(scenario, overrides, specs, bool(derive_gains))
    names = check_names(list(controllers or [str(base.get("controller_type", "ntstc"))]))
    n = sc.robot.dof
    all_draws = _draws(base, specs, seed, int(draws), n, label)
    d = Path(out) if out is not None else Path("results") / f"sweep-{Path(label).stem}"
    ident = identity(text, specs, seed)
    manifest = {
        "scenario": label,
        "draws": int(draws),
        "vary": [s.text() for s in specs],
        "controllers": names,
        "seed": int(seed),
        "overrides": overrides if isinstance(overrides, list) else [],
        "gains": gains,
        **ident,
    }
    value_cols = sorted({c for dr in all_draws for c in dr.values}, key=_column_order(specs, n))
    sch = schema(value_cols, n)
    check_manifest(d, ident)  # (refused before anything is written: sweep.json, then the parts)
    scan = scan_parts(d, sch, ident)
    prepare_output(d)
    write_manifest(d, manifest, text)
    run = _Run(d, base, label, all_draws, names, sch, ident, stream)
    computed = run.compute(scan, scheduler, workers, chunk, progress, scheduler_timeout)
    scan = scan_parts(d, sch, ident)  # (the table is built from checked parts only)
    if scan.rejected:  # (damaged while this sweep ran: computed again, once)
        computed += run.compute(scan, scheduler, workers, chunk, progress, scheduler_timeout)
        scan = scan_parts(d, sch, ident)
    run.require_complete(scan)
    table, path = write_table(d, scan, int(draws), names)
    summ, files = _summary(table, manifest, specs, run, value_cols, figures)
    return SweepResult(d, table, summ, computed, [path, *files], time.perf_counter() - t0,
                       run.rejected)  # fmt: skip


def _summary(
    table: Any,
    manifest: dict[str, Any],
    specs: list[VarySpec],
    run: _Run,
    value_cols: list[str],
    figures: bool,
) -> tuple[dict[str, Any], list[Path]]:
    """``summary.json``, ``summary.md`` and the figures; the summary and the files."""
    from .summary import summarize, write_summary

    summ = summarize(table, run.names, manifest, specs, run.d, run.base)
    files = write_summary(run.d, summ)
    if figures:
        from .figures import plot_sweep

        files += plot_sweep(table, summ, value_cols, run.d, run.base, run.label)
    return summ, files


def _column_order(specs: list[VarySpec], n: int) -> Any:
    keys = {s.key: i for i, s in enumerate(specs)}

    def order(col: str) -> tuple[int, int]:
        key, _, j = col.partition("[")
        return keys.get(key, len(keys)), int(j[:-1]) if j else 0

    return order


@dataclass
class _Run:
    """One call's work in its directory: the pairs still to compute, the parts, the reports."""

    d: Path
    base: dict[str, Any]
    label: str
    all_draws: list[Draw]
    names: list[str]
    sch: Any
    ident: dict[str, Any]
    stream: TextIO | None
    rejected: list[Path] = field(default_factory=list)

    def _say(self, text: str) -> None:
        print(f"supertwist sweep: {text}", file=self.stream if self.stream else sys.stderr)

    def _reject(self, scan: PartScan) -> None:
        """Move the parts that failed their checks aside, and say so, each by name."""
        for (path, why), dest in zip(scan.rejected, reject_parts(self.d, scan.rejected),
                                     strict=True):  # fmt: skip
            self._say(f"{path} rejected: {why}; moved to {dest}, its runs are computed again")
            self.rejected.append(dest)

    def require_complete(self, scan: PartScan) -> None:
        """SupertwistError when a requested pair is missing from the checked parts."""
        have = scan.pairs()
        missing = [(dr.index, c) for dr in self.all_draws for c in self.names
                   if (dr.index, c) not in have]  # fmt: skip
        if missing:
            raise SupertwistError(
                f"{len(missing)} runs are missing from {self.d / 'parts'} (e.g. draw "
                f"{missing[0][0]}, {missing[0][1]}): parts were damaged while the sweep ran; "
                "rerun the same command to compute them"
            )

    def compute(
        self,
        scan: PartScan,
        scheduler: str | None,
        workers: int | None,
        chunk: int | None,
        progress: bool,
        scheduler_timeout: float,
    ) -> int:
        """Run the (draw, controller) pairs not in the good parts of ``scan``; how many."""
        self._reject(scan)
        done = scan.pairs()
        items = [
            WorkItem(dr.index, dr.seed, dr.values, dr.overrides, todo)
            for dr in self.all_draws
            if (todo := [c for c in self.names if (dr.index, c) not in done])
        ]
        pairs = sum(len(it.controllers) for it in items)
        if not items:
            return 0
        from tqdm.auto import tqdm

        total = len(self.all_draws) * len(self.names)
        bar = tqdm(total=total, initial=total - pairs, desc=f"sweep {Path(self.label).stem}",
                   unit="run", disable=not progress,
                   file=self.stream if self.stream is not None else sys.stderr)  # fmt: skip

        def on_rows(rows: list[dict[str, Any]]) -> None:
            write_part(self.d, rows, self.sch, self.ident)
            bar.update(len(rows))

        try:
            if scheduler is None and workers == 0:
                run_tasks(self.base, self.label, chunked(items, chunk or 1), on_rows)
                return pairs
            with cluster_client(scheduler, workers, scheduler_timeout=scheduler_timeout) as (
                client,
                nthreads,
            ):
                size = chunk or max(1, min(16, math.ceil(len(items) / (8 * nthreads))))
                run_tasks(self.base, self.label, chunked(items, size), on_rows, client=client)
        finally:
            bar.close()
        return pairs
