"""Pool training seeds: each run's wall clock, chosen checkpoint, validation and test rows, and the
mean +- std over the runs.

    python training/summarize_seeds.py runs/ab_seed0 runs/ab-seed1 runs/ab-seed2 runs/ab-seed3 runs/ab-seed4 \
        --evaluations runs/evaluation_ab_seed0.json runs/evaluation_ab_seed1.json runs/evaluation_ab_seed2.json \
                      runs/evaluation_ab_seed3.json runs/evaluation_ab_seed4.json \
        --reference policies/adaptive_gait

Each run directory gives its ``timing.json`` (wall clock of the run, every session) and its
``selection.json`` (``training/select_checkpoint.py``: the chosen checkpoint and its validation
row); each ``--evaluations`` file (one per run, in the same order, from ``training/evaluate.py``)
gives the rows of ``--controller`` (default ``Adaptive RL``) per terrain. ``--reference RUN`` (a
run or an exported policy directory with ``timing.json``) is the run whose wall clock the others
are measured against. Over the runs: the mean +- sample std (ddof 1) of the per-run mean
distances, and the falls summed with the trials. Writes ``--json`` and ``--table`` (Markdown) when
given and prints the table. Nothing is re-run: the figures are those the files hold.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from quadctl.cli import ArgumentParser, command, output_path
from quadctl.errors import UsageError
from quadctl.fileio import write_json_atomic, write_text_atomic


def _read_json(path: Path, what: str) -> dict[str, Any]:
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise UsageError(f"{path}: no {what} (expected {path.name})") from None
    except json.JSONDecodeError as exc:
        raise UsageError(f"{path}: not valid JSON ({exc})") from None


def run_record(run_dir: Path, evaluation: Path | None, controller: str) -> dict[str, Any]:
    """One run's figures: wall clock, chosen checkpoint, validation row, test rows per terrain."""
    try:
        return _run_record(run_dir, evaluation, controller)
    except (KeyError, TypeError) as exc:
        files = f"{run_dir}/timing.json, {run_dir}/selection.json" + ("" if evaluation is None else f", {evaluation}")
        raise UsageError(f"{files}: not the records the tools write (missing or malformed {exc})") from None


def _run_record(run_dir: Path, evaluation: Path | None, controller: str) -> dict[str, Any]:
    timing = _read_json(run_dir / "timing.json", "run timing")
    selection = _read_json(run_dir / "selection.json", "checkpoint selection (run training/select_checkpoint.py)")
    chosen = selection["chosen"]
    record: dict[str, Any] = {
        "run": str(run_dir),
        "wall_clock_s": float(timing["wall_clock_s"]),
        "sessions": len(timing.get("sessions", [])),
        "chosen_step": int(chosen["step"]),
        "validation": {k: chosen[k] for k in ("distance_mean", "distance_std", "falls", "trials")},
        "test": {},
    }
    if evaluation is not None:
        rows = [r for r in _read_json(evaluation, "evaluation")["rows"] if r["controller"] == controller]
        if not rows:
            raise UsageError(f"{evaluation}: no row of controller {controller!r}")
        record["evaluation"] = str(evaluation)
        record["test"] = {
            r["terrain"]: {k: r[k] for k in ("distance_mean", "distance_std", "falls", "trials")} for r in rows
        }
    return record


def pool(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Mean +- std (ddof 1) over runs of the per-run mean distances; falls and trials summed."""
    d = np.array([r["distance_mean"] for r in rows], dtype=float)
    return {
        "runs": len(rows),
        "distance_mean": float(d.mean()),
        "distance_std_over_runs": float(d.std(ddof=1)) if len(d) > 1 else math.nan,
        "falls": int(sum(r["falls"] for r in rows)),
        "trials": int(sum(r["trials"] for r in rows)),
    }


def summarize(records: list[dict[str, Any]], reference_wall_s: float | None) -> dict[str, Any]:
    terrains = list(records[0]["test"])
    for r in records[1:]:
        if list(r["test"]) != terrains:
            raise UsageError(f"{r['run']}: test terrains {list(r['test'])} differ from the first run's {terrains}")
    for r in records:
        r["wall_clock_share"] = None if reference_wall_s is None else r["wall_clock_s"] / reference_wall_s
    return {
        "reference_wall_clock_s": reference_wall_s,
        "runs": records,
        "pooled": {
            "validation": pool([r["validation"] for r in records]),
            "test": {t: pool([r["test"][t] for r in records]) for t in terrains},
        },
    }


def _cell(row: dict[str, Any]) -> str:
    return f"{row['distance_mean']:.2f} +- {row['distance_std']:.2f} m, {row['falls']}/{row['trials']} falls"


def _pooled_cell(p: dict[str, Any]) -> str:
    falls = f"{p['falls']} fall" + ("" if p["falls"] == 1 else "s")
    return f"{p['distance_mean']:.2f} +- {p['distance_std_over_runs']:.2f} m, {falls} in {p['trials']}"


def table(summary: dict[str, Any]) -> str:
    """The Markdown table: one row per run (distance +- std over its trials), then the pooled row
    (mean +- std over the runs)."""
    terrains = list(summary["pooled"]["test"])
    head = ["run", "wall-clock", "chosen checkpoint", "validation", *[f"test, {t}" for t in terrains]]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in summary["runs"]:
        wall = f"{r['wall_clock_s']:.0f} s"
        if r["wall_clock_share"] is not None:
            wall += f" ({100 * r['wall_clock_share']:.1f} %)"
        cells = [r["run"], wall, f"{r['chosen_step'] / 1e6:.2f} M", _cell(r["validation"])]
        lines.append("| " + " | ".join(cells + [_cell(r["test"][t]) for t in terrains]) + " |")
    p = summary["pooled"]
    pooled = [f"mean +- std over the {p['validation']['runs']} runs", "", "", _pooled_cell(p["validation"])]
    lines.append("| " + " | ".join(pooled + [_pooled_cell(p["test"][t]) for t in terrains]) + " |")
    return "\n".join(lines) + "\n"


@command
def main(argv: list[str] | None = None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument("runs", type=Path, nargs="+", help="run directories (timing.json and selection.json)")
    p.add_argument("--evaluations", type=Path, nargs="+", help="one training/evaluate.py JSON per run, same order")
    p.add_argument("--controller", default="Adaptive RL", help="the evaluation rows to pool (their controller)")
    p.add_argument("--reference", type=Path, help="a run whose wall clock the others are measured against")
    p.add_argument("--json", type=output_path, help="write the summary here")
    p.add_argument("--table", type=output_path, help="write the Markdown table here")
    args = p.parse_args(argv)
    if args.evaluations is not None and len(args.evaluations) != len(args.runs):
        p.error(f"--evaluations gives {len(args.evaluations)} files for {len(args.runs)} runs (one per run)")
    evaluations = args.evaluations or [None] * len(args.runs)
    records = [run_record(r, e, args.controller) for r, e in zip(args.runs, evaluations, strict=True)]
    reference = None
    if args.reference is not None:
        reference = float(_read_json(args.reference / "timing.json", "run timing")["wall_clock_s"])
    summary = summarize(records, reference)
    text = table(summary)
    if args.json is not None:
        write_json_atomic(args.json, summary)
    if args.table is not None:
        write_text_atomic(args.table, text)
    print(text, end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
