"""The strongest-fixed-gait search (quadctl.gait_search, training/search_gait.py): its stages, its
rule, its ranges, and another robot's search."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import load_script

from quadctl.envs.config import EnvConfig
from quadctl.evaluation import selection_key
from quadctl.footholds import Footholds
from quadctl.gait import PARAM_NAMES, GaitRanges, load_gait
from quadctl.gait_search import SearchConfig, search_gait
from quadctl.parallel import LocalExecutor
from quadctl.robot import load_robot
from quadctl.splits import split_seeds
from quadctl.suite import suite_terrain

TINY = SearchConfig(candidates=3, refine=2, keep=2, trials=1, seconds=0.6, final_trials=1, final_seconds=0.6)


def _search(robot: str, kind: str = "bumps", level: int = 3):
    ranges = GaitRanges.for_robot(load_robot(robot))
    base = EnvConfig(robot=robot, terrain=suite_terrain(kind, level, split_seeds("train", 1)))
    return search_gait(base, LocalExecutor(), TINY, ranges=ranges), ranges


@pytest.mark.parametrize("robot", ["quadctl", "go1"])
def test_search_stages_rule_and_ranges(robot):
    result, ranges = _search(robot)
    stages = [r["stage"] for r in result.rows]
    assert stages == ["explore"] * TINY.candidates + ["refine"] * TINY.refine + ["final"] * TINY.keep
    # The robot's default gait is the first candidate; every candidate lies within the robot's ranges.
    default = ranges.defaults()
    assert all(result.rows[0]["params"][n] == pytest.approx(getattr(default, n)) for n in PARAM_NAMES)
    lo, hi = ranges.lows(), ranges.highs()
    for row in result.rows:
        x = np.array([row["params"][n] for n in PARAM_NAMES])
        assert np.all(x >= lo - 1e-12) and np.all(x <= hi + 1e-12), row["params"]
    # The winner is the final row the checkpoint rule ranks first, and every simulated second counts.
    finals = [r for r in result.rows if r["stage"] == "final"]
    winner = min(finals, key=lambda r: selection_key(r["row"]))
    assert result.best.to_dict() == winner["params"]
    assert result.best_row.distance_mean == winner["row"]["distance_mean"]
    trials = TINY.candidates + TINY.refine + TINY.keep
    assert result.sim_seconds == pytest.approx(trials * TINY.seconds, abs=0.1)


def test_another_robots_ranges_are_its_own():
    quad, go1 = GaitRanges.for_robot(load_robot("quadctl")), GaitRanges.for_robot(load_robot("go1"))
    assert quad == GaitRanges()
    assert go1.body_height.max > quad.body_height.max and go1.step_length.max > quad.step_length.max


def test_search_gait_script_writes_the_robots_own_files(tmp_path, monkeypatch):
    script = load_script("training/search_gait.py")
    monkeypatch.setattr(script, "SearchConfig", lambda seed: SearchConfig(**{**vars(TINY), "seed": seed}))
    out, records = tmp_path / "gaits", tmp_path / "records"
    assert (
        script.main(
            ["--robot", "go1", "--kinds", "bumps", "--levels", "3", "--json-dir", str(records), "--out", str(out)]
        )
        == 0
    )
    gait = load_gait(out / "bumps_L3.yaml")
    go1 = GaitRanges.for_robot(load_robot("go1"))
    assert go1.body_height.min <= gait.body_height <= go1.body_height.max
    assert (records / "bumps_L3.json").is_file()


def test_search_gait_script_searches_with_footholds(tmp_path, monkeypatch):
    import json

    import yaml

    script = load_script("training/search_gait.py")
    monkeypatch.setattr(script, "SearchConfig", lambda seed: SearchConfig(**{**vars(TINY), "seed": seed}))
    bases = []

    def spy(base, *args, **kwargs):
        bases.append(base)
        return search_gait(base, *args, **kwargs)

    monkeypatch.setattr(script, "search_gait", spy)
    out, records = tmp_path / "gaits", tmp_path / "records"
    argv = ["--footholds", "--kinds", "stairs_up", "--levels", "1", "--json-dir", str(records), "--out", str(out)]
    assert script.main(argv) == 0
    assert [b.footholds for b in bases] == [Footholds()]  # every candidate walked with footholds
    assert json.loads((records / "stairs_up_L1.json").read_text())["source"]["footholds"] == Footholds().to_dict()
    assert yaml.safe_load((out / "stairs_up_L1.yaml").read_text())["name"] == "search_footholds_stairs_up_L1"
    # Without the flag the search walks blind, and the default directories are the blind ones.
    assert script.main(argv[1:]) == 0
    assert bases[-1].footholds is None
    assert script.FOOTHOLD_GAIT_DIR == script.GAIT_DIR.parent / "search_footholds"
