"""Command-tracking trials (quadctl.command_tracking) and the selection of command policies."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import REPO_ROOT, load_script

from quadctl.command_tracking import (
    TARGET_VELOCITY_ERROR,
    TARGET_YAW_RATE_ERROR,
    command_grid,
    summarise_tracking,
    track_command,
    tracking_score,
    trailing_mean,
)
from quadctl.commands import CommandRanges
from quadctl.envs import make_env
from quadctl.envs.command_walk import CommandWalkEnv, command_terrain
from quadctl.training import TrainConfig, train


def _script(name):
    return load_script(f"training/{name}.py")


def test_trailing_mean_is_the_mean_of_the_last_window_rows():
    rng = np.random.default_rng(0)
    x = rng.normal(size=(23, 3))
    got = trailing_mean(x, 5)
    want = np.array([x[max(i - 4, 0) : i + 1].mean(axis=0) for i in range(len(x))])
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)


def test_command_grid_spans_each_range_with_its_count():
    ranges = CommandRanges(vx=(-0.5, 1.0), vy=(-0.2, 0.2), yaw_rate=(-1.0, 1.0))
    grid = command_grid(ranges, (4, 3, 2))
    assert len(grid) == 24 and len(set(grid)) == 24
    vx, vy, wz = np.array(grid).T
    assert sorted(set(vx)) == pytest.approx([-0.5, 0.0, 0.5, 1.0])
    assert sorted(set(vy)) == pytest.approx([-0.2, 0.0, 0.2])
    assert sorted(set(wz)) == pytest.approx([-1.0, 1.0])


def _flat_env(seconds):
    config = CommandWalkEnv.default_config.replace(
        terrain=command_terrain(0, (0,)), episode_seconds=seconds + 1.0, randomization=None
    )
    return make_env(config)


def test_track_command_measures_errors_against_the_command_it_holds():
    env = _flat_env(3.0)
    walk = track_command(env, None, (0.4, 0.0, 0.0), 3.0, 1.0, 0.5, seed=1, terrain_seed=None)
    env.close()
    assert not walk["fell"] and not walk["left_terrain"]
    steps = round(2.0 / 0.02)
    assert len(walk["sq_vel"]) == len(walk["sq_vel_instant"]) == steps
    summary = summarise_tracking([walk])
    assert summary["rms_velocity_error"] < 0.25  # the command-following gait does walk at 0.4 m/s
    # Windowing removes the within-cycle sway: never more error than the instantaneous figure.
    assert summary["rms_velocity_error"] <= summary["rms_velocity_error_instant"]
    env = _flat_env(3.0)
    standing = track_command(env, None, (0.0, 0.0, 0.0), 3.0, 1.0, 0.5, seed=1, terrain_seed=None)
    env.close()
    # Standing still, measured against 0.4 m/s, would be ~0.4 m/s of error; against 0 it is small.
    assert summarise_tracking([standing])["rms_velocity_error"] < 0.1


def test_tracking_score_is_the_errors_in_units_of_their_targets():
    at_targets = {"rms_velocity_error": TARGET_VELOCITY_ERROR, "rms_yaw_rate_error": TARGET_YAW_RATE_ERROR}
    assert tracking_score(at_targets) == pytest.approx(2.0)
    assert tracking_score({"rms_velocity_error": 0.05, "rms_yaw_rate_error": 0.4}) == pytest.approx(2.5)


def _row(step, falls, score, stand_falls=0, stand=0.01):
    return {
        "step": step,
        "falls": falls,
        "tracking_score": score,
        "stand_falls": stand_falls,
        "stand_displacement_max": stand,
    }


def test_command_policies_are_chosen_by_falls_then_standing_then_tracking_score():
    choose = _script("select_checkpoint").choose_tracking
    rows = [_row(1, 0, 3.0), _row(2, 1, 1.0), _row(3, 0, 2.5), _row(4, 0, 2.5)]
    assert choose(rows)["step"] == 4
    # A fall while told to stand counts as a fall.
    assert choose([_row(1, 0, 3.0), _row(2, 0, 1.0, stand_falls=1)])["step"] == 1
    # Standing within 5 cm comes before tracking: the better tracker that drifts 5 cm loses.
    assert choose([_row(1, 0, 3.0, stand=0.049), _row(2, 0, 1.0, stand=0.05)])["step"] == 1
    # When none stands within the target, tracking decides.
    assert choose([_row(1, 0, 3.0, stand=0.09), _row(2, 0, 1.0, stand=0.06)])["step"] == 2


def test_select_checkpoint_ranks_a_command_run_by_tracking(tmp_path):
    env = CommandWalkEnv.default_config.replace(
        terrain=command_terrain(1, (0, 1)), episode_seconds=2.0, randomization=None
    )
    config = TrainConfig(
        env=env,
        total_timesteps=1024,
        n_envs=2,
        n_steps=256,
        batch_size=256,
        n_epochs=1,
        checkpoint_every=512,
        eval_every=1024,
        eval_terrain_seeds=(10_000,),
        eval_seconds=1.0,
        net_arch=(16, 16),
    )
    run_dir = tmp_path / "cmd"
    train(config, run_dir, progress_bar=False)
    assert _script("select_checkpoint").main([str(run_dir), "--trials", "2", "--seconds", "1.2"]) == 0
    record = json.loads((run_dir / "selection.json").read_text())
    assert record["rule"].startswith("command grid 3x3x3")
    assert [r["checkpoint"] for r in record["rows"]] == ["step_0000000512", "step_0000001024"]
    assert "zero-command" in record["rule"]
    # --reuse takes rows ranked by this rule only: a record of the old rule (no standing figures) is refused.
    old = {**record, "rule": "command grid 3x3x3: fewest falls, then lowest tracking score, then later step"}
    (run_dir / "selection.json").write_text(json.dumps(old))
    from quadctl.errors import UsageError

    with pytest.raises(UsageError, match="ranked by another rule"):
        _script("select_checkpoint").main.__wrapped__([str(run_dir), "--trials", "2", "--seconds", "1.2", "--reuse"])
    (run_dir / "selection.json").write_text(json.dumps(record))
    assert _script("select_checkpoint").main([str(run_dir), "--trials", "2", "--seconds", "1.2", "--reuse"]) == 0
    # A checkpoint the record does not hold (a run extended since) walks the same trials.
    (run_dir / "selection.json").write_text(json.dumps({**record, "rows": record["rows"][:1]}))
    assert _script("select_checkpoint").main([str(run_dir), "--trials", "2", "--seconds", "1.2", "--reuse"]) == 0
    assert json.loads((run_dir / "selection.json").read_text())["rows"] == record["rows"]
    with pytest.raises(UsageError, match="--confirm applies to the distance rule"):
        _script("select_checkpoint").main.__wrapped__([str(run_dir), "--trials", "2", "--confirm", "2"])
    for row in record["rows"]:
        assert row["trials"] == 27 and np.isfinite(row["tracking_score"])
        assert row["tracking_score"] == pytest.approx(tracking_score(row))
        assert 0 <= row["stand_falls"] <= 10 and 0.0 <= row["stand_displacement_max"] < 1.0


def test_the_shipped_command_policy_tracks_forward_and_turning_commands():
    from quadctl.training import load_policy

    trained = load_policy(REPO_ROOT / "policies" / "command_walk")
    assert trained.env.commands is not None and trained.env.observation == "proprio"
    config = trained.env.replace(terrain=command_terrain(0, (0,)), episode_seconds=6.0, randomization=None)
    env = make_env(config)
    try:
        trials = {
            cmd: track_command(env, trained.policy, cmd, 5.0, 1.0, 0.5, seed=3, terrain_seed=None)
            for cmd in ((0.8, 0.0, 0.0), (0.3, 0.0, 1.0))
        }
    finally:
        env.close()
    for cmd, trial in trials.items():
        s = summarise_tracking([trial])
        assert not trial["fell"], cmd
        # Both commands are far from standing still (0.8 m/s; 1 rad/s): errors of a policy that
        # ignored them would be ~0.8 m/s and ~1 rad/s.
        assert s["rms_velocity_error"] < 0.25 and s["rms_yaw_rate_error"] < 0.4, (cmd, s)


def test_evaluate_commands_writes_its_tables_with_and_without_hold_params(tmp_path):
    """A small grid end to end: both controllers on both terrains, the zero-command trials, the
    JSON record says whether the policy ran with hold_params (the gait keeps its parameters under
    the zero command), which leaves every non-zero command's trial as it was."""
    script = _script("evaluate_commands")
    records = {}
    for hold in (False, True):
        out = tmp_path / str(hold)
        argv = ["--grid", "2", "1", "2", "--seconds", "1.5", "--settle", "0.5", "--zero-trials", "2"]
        argv += ["--json", str(out / "c.json"), "--table", str(out / "c.md"), "--plot", str(out / "c.png")]
        assert script.main([*argv, *(["--hold-params"] if hold else [])]) == 0
        records[hold] = json.loads((out / "c.json").read_text())
        assert (out / "c.md").is_file() and (out / "c.png").is_file()
    assert records[True]["hold_params"] and not records[False]["hold_params"]
    for record in records.values():
        assert set(record["zero_command"]) == set(record["results"])
        assert all(z["trials"] == 2 for z in record["zero_command"].values())
    # The grid has no zero command: hold_params changes none of its trials.
    assert records[True]["results"] == records[False]["results"]
    # It reaches the policy's zero-command trials (held parameters: the trunk stays closer to where
    # it stood), and leaves the model-based controller's as they were.
    assert {row.split(" | ")[0] for row in records[True]["zero_command"]} == {"Learned", "Model-based"}
    for row, held in records[True]["zero_command"].items():
        free = records[False]["zero_command"][row]
        if row.startswith("Learned"):
            assert held["max_displacement"] < free["max_displacement"], row
        else:
            assert held == free, row
