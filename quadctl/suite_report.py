"""The terrain-suite evaluation: every controller on every terrain kind and level, on test terrain.

Rows, per kind and level (:mod:`quadctl.suite`), each on the same test terrains and starts:

- ``Default gait``: the baseline controller with the robot's default gait (the reference row);
- ``Tuned fixed gait``: the baseline with the best constant gait a MuJoCo search found for that
  kind and level on training terrains (``gaits/search/``, ``training/search_gait.py``);
- ``CasADi gait``: the baseline with the gait the calibrated CasADi tuner chose (``gaits/casadi/``);
- the learned policies given (``Residual RL``, ``Adaptive RL``), each in its own environment.

Every headline ratio is a learned controller's mean distance over the tuned fixed gait's. Each
row reports the mean distance with its 95 % bootstrap interval, the completion rate (trials that
crossed the finish line), falls, trials that left their terrain, the mean distance counted only
up to where a trial first left its terrain ("On terrain"), cost of transport and Froude number.
:func:`write_report` writes them as JSON, a Markdown table and a PNG.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from quadctl.envs.config import EnvConfig
from quadctl.evaluation import RowSummary, trial_specs
from quadctl.fileio import atomic_path, write_json_atomic, write_text_atomic
from quadctl.footholds import Footholds
from quadctl.gait import GaitParams
from quadctl.parallel import Executor
from quadctl.splits import split_seeds
from quadctl.suite import CASADI_ROW, TUNED_ROW, suite_env
from quadctl.training.fanout import RowJob, evaluate_rows, policy_files
from quadctl.training.policies import TrainedPolicy

#: Reset seeds of the suite's trials: trial i starts from reset seed RESET_SEED_START + i.
RESET_SEED_START = 1000
BASELINES = ("Default gait", TUNED_ROW, CASADI_ROW)


@dataclass
class SuiteRow:
    """One row of the suite: a controller on one kind and level."""

    controller: str
    kind: str
    level: int
    summary: RowSummary


def suite_jobs(
    kinds: Sequence[str],
    levels: Sequence[int],
    trials: int,
    seconds: float,
    gaits: dict[str, Callable[[str, int], GaitParams | None]],
    policies: dict[str, TrainedPolicy],
    footholds: dict[str, Footholds] | None = None,
    split: str = "test",
    seed_offset: int = 0,
    reset_seed_start: int = RESET_SEED_START,
) -> tuple[list[tuple[str, str, int]], list[RowJob], list[str]]:
    """The rows to run: (controller, kind, level) keys, their jobs, and the rows that could not be
    built (a fixed gait not searched or tuned yet), as messages. ``footholds``: the fixed-gait rows
    (by name) that walk with foothold heights from the terrain map, and their settings. Trial i
    walks terrain seed ``seed_offset + i`` of ``split`` (the suite's results: the test split from
    its start) from reset seed ``reset_seed_start + i``."""
    seeds = list(split_seeds(split, trials, seed_offset))
    specs = trial_specs(seeds, trials, reset_seed_start)
    keys, jobs, missing = [], [], []
    files = {name: policy_files(p.data) for name, p in policies.items()}
    for kind in kinds:
        for level in levels:
            for name, gait_of in gaits.items():
                gait = gait_of(kind, level)
                if gait is None:
                    missing.append(f"{name} on {kind} L{level}: no gait file")
                    continue
                env = suite_env(EnvConfig(gait=gait), kind, level, tuple(seeds), seconds)
                if footholds and name in footholds:
                    env = env.replace(footholds=footholds[name])
                keys.append((name, kind, level))
                jobs.append(RowJob(env.to_dict(), None, specs, seconds, name, f"{kind} L{level}"))
            for name, policy in policies.items():
                env = suite_env(policy.env, kind, level, tuple(seeds), seconds)
                keys.append((name, kind, level))
                jobs.append(RowJob(env.to_dict(), files[name], specs, seconds, name, f"{kind} L{level}"))
    return keys, jobs, missing


def run_suite(
    kinds: Sequence[str],
    levels: Sequence[int],
    trials: int,
    seconds: float,
    gaits: dict[str, Callable[[str, int], GaitParams | None]],
    policies: dict[str, TrainedPolicy],
    executor: Executor,
    footholds: dict[str, Footholds] | None = None,
    split: str = "test",
    seed_offset: int = 0,
    reset_seed_start: int = RESET_SEED_START,
) -> tuple[list[SuiteRow], list[str]]:
    """Run every row (see :func:`suite_jobs`, which takes the trial seeds' arguments) on ``executor``."""
    keys, jobs, missing = suite_jobs(
        kinds, levels, trials, seconds, gaits, policies, footholds, split, seed_offset, reset_seed_start
    )
    results = evaluate_rows(jobs, executor)
    rows = [SuiteRow(c, k, lv, summary) for (c, k, lv), (summary, _) in zip(keys, results, strict=True)]
    return rows, missing


def _fmt(r: RowSummary) -> str:
    done = "" if np.isnan(r.completion_rate) else f"{100 * r.completion_rate:.0f}%"
    return (
        f"{r.distance_mean:.2f} [{r.distance_ci_low:.2f}, {r.distance_ci_high:.2f}] m | {done} | "
        f"{r.falls}/{r.trials} | {r.left_terrain} | {r.on_terrain_distance_mean:.2f} m | "
        f"{r.cost_of_transport:.2f} | {r.froude:.2f}"
    )


#: The row of the tuned fixed gait with foothold heights from the terrain map (EnvConfig.footholds).
FOOTHOLD_ROW = "Tuned fixed gait + footholds"
#: The fixed-gait rows each learned row's distance is divided by, with their column headers.
REFERENCE_ROWS: tuple[tuple[str, str], ...] = (
    (TUNED_ROW, "vs tuned fixed gait"),
    (FOOTHOLD_ROW, "vs tuned + footholds"),
)


def markdown_table(rows: list[SuiteRow]) -> str:
    """The suite as a Markdown table, with each row's ratio to the tuned fixed gait (and, when the
    suite has its rows, to the tuned fixed gait with footholds)."""
    present = {r.controller for r in rows}
    refs = [(name, header) for k, (name, header) in enumerate(REFERENCE_ROWS) if k == 0 or name in present]
    base = {name: {(r.kind, r.level): r.summary for r in rows if r.controller == name} for name, _ in refs}
    lines = [
        "| Terrain | Level | Controller | Distance [95% CI] | Completed | Falls | Left terrain | On terrain | CoT "
        "| Froude | " + " | ".join(header for _, header in refs) + " |",
        "|---|---|---|---|---|---|---|---|---|---|" + "---|" * len(refs),
    ]
    for r in rows:
        ratios = []
        for name, _ in refs:
            ref = base[name].get((r.kind, r.level))
            ok = ref is not None and r.controller != name and ref.distance_mean > 0
            ratios.append(f"{r.summary.distance_mean / ref.distance_mean:.2f}x" if ok else "")
        lines.append(f"| {r.kind} | {r.level} | {r.controller} | {_fmt(r.summary)} | " + " | ".join(ratios) + " |")
    return "\n".join(lines) + "\n"


def plot_suite(rows: list[SuiteRow], path: Path) -> None:
    """PNG: mean distance with its 95 % interval against level, one panel per kind."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    kinds = list(dict.fromkeys(r.kind for r in rows))
    controllers = list(dict.fromkeys(r.controller for r in rows))
    fig, axes = plt.subplots(1, len(kinds), figsize=(3.6 * len(kinds), 3.6), sharey=False, squeeze=False)
    for ax, kind in zip(axes[0], kinds, strict=True):
        for k, name in enumerate(controllers):
            sel = sorted((r for r in rows if r.kind == kind and r.controller == name), key=lambda r: r.level)
            if not sel:
                continue
            x = np.array([r.level for r in sel]) + 0.08 * (k - len(controllers) / 2)
            mean = np.array([r.summary.distance_mean for r in sel])
            err = np.array(
                [
                    [m - r.summary.distance_ci_low, r.summary.distance_ci_high - m]
                    for m, r in zip(mean, sel, strict=True)
                ]
            ).T
            ax.errorbar(x, mean, yerr=err, fmt="o-", capsize=3, ms=3, lw=1, label=name)
        ax.set_title(kind)
        ax.set_xlabel("level")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("distance in the trial [m] (95% CI)")
    axes[0][-1].legend(fontsize=7)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=100, format="png")
    plt.close(fig)


def write_report(
    rows: list[SuiteRow], missing: list[str], meta: dict, json_path: Path, table_path: Path, plot_path: Path
) -> str:
    """Write the suite's JSON, Markdown table and PNG; returns the table."""
    table = markdown_table(rows)
    write_json_atomic(
        json_path,
        {
            **meta,
            "missing_rows": missing,
            "rows": [{"controller": r.controller, "kind": r.kind, "level": r.level, **asdict(r.summary)} for r in rows],
        },
    )
    write_text_atomic(table_path, table)
    plot_suite(rows, plot_path)
    return table
