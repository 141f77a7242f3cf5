"""training/summarize_seeds.py: the figures over training seeds, pooled from the runs' own records."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import load_script

from quadctl.errors import UsageError

SUMMARIZE = load_script("training/summarize_seeds.py")


def _row(controller: str, terrain: str, distance: float, falls: int) -> dict:
    return {"controller": controller, "terrain": terrain, "trials": 20, "distance_mean": distance,
            "distance_std": 0.5, "falls": falls}  # fmt: skip


def _run(tmp_path, name: str, wall: float, validation: float, rough: float, falls: int):
    run = tmp_path / name
    run.mkdir()
    (run / "timing.json").write_text(json.dumps({"wall_clock_s": wall, "sessions": [{}]}))
    chosen = {"step": 700_000, "distance_mean": validation, "distance_std": 0.3, "falls": 0, "trials": 20}
    (run / "selection.json").write_text(json.dumps({"chosen": chosen, "rows": [chosen]}))
    evaluation = tmp_path / f"evaluation_{name}.json"
    rows = [_row("Baseline", "rough L4", 4.7, 0), _row("Adaptive RL", "rough L4", rough, falls),
            _row("Adaptive RL", "flat", rough + 1.0, 0)]  # fmt: skip
    evaluation.write_text(json.dumps({"rows": rows}))
    return run, evaluation


def test_runs_are_pooled_as_mean_and_std_over_runs_with_falls_summed(tmp_path, capsys):
    made = [_run(tmp_path, f"s{i}", 900.0 + 100 * i, 21.0 + i, 20.0 + 2 * i, i % 2) for i in range(3)]
    ref = tmp_path / "ref"
    ref.mkdir()
    (ref / "timing.json").write_text(json.dumps({"wall_clock_s": 2000.0}))
    out = tmp_path / "summary.json"
    argv = [str(r) for r, _ in made] + ["--evaluations", *[str(e) for _, e in made]]
    assert SUMMARIZE.main([*argv, "--reference", str(ref), "--json", str(out), "--table", str(tmp_path / "t.md")]) == 0
    summary = json.loads(out.read_text())
    rough = summary["pooled"]["test"]["rough L4"]
    assert rough["distance_mean"] == pytest.approx(22.0)
    assert rough["distance_std_over_runs"] == pytest.approx(np.std([20.0, 22.0, 24.0], ddof=1))
    assert (rough["falls"], rough["trials"]) == (1, 60)  # only the Adaptive RL rows, falls summed
    assert summary["pooled"]["validation"]["distance_mean"] == pytest.approx(22.0)
    assert [r["wall_clock_share"] for r in summary["runs"]] == pytest.approx([0.45, 0.5, 0.55])
    printed = capsys.readouterr().out
    assert printed == (tmp_path / "t.md").read_text()
    assert "| 900 s (45.0 %) | 0.70 M |" in printed
    assert "22.00 +- 2.00 m, 1 fall in 60" in printed


def test_bad_inputs_name_the_file_and_what_is_wrong(tmp_path):
    run, evaluation = _run(tmp_path, "a", 900.0, 21.0, 20.0, 0)
    with pytest.raises(UsageError, match="gives 2 files for 1 runs"):
        SUMMARIZE.main.__wrapped__([str(run), "--evaluations", str(evaluation), str(evaluation)])
    with pytest.raises(UsageError, match="no row of controller 'Residual RL'"):
        SUMMARIZE.main.__wrapped__([str(run), "--evaluations", str(evaluation), "--controller", "Residual RL"])
    (run / "selection.json").unlink()
    with pytest.raises(UsageError, match=r"selection\.json: no checkpoint selection"):
        SUMMARIZE.main.__wrapped__([str(run)])
    (run / "selection.json").write_text(json.dumps({"rows": []}))
    with pytest.raises(UsageError, match="missing or malformed 'chosen'"):
        SUMMARIZE.main.__wrapped__([str(run)])
