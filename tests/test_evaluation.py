"""Trial metrics: simulated time, distance along the start heading, fall detection, summaries."""

from __future__ import annotations

import re

import numpy as np
import pytest

from quadctl.envs import AdaptiveGaitEnv
from quadctl.errors import UsageError
from quadctl.evaluation import GRAVITY, RowSummary, TrialResult, run_trial, zero_policy


def test_trial_uses_simulated_time_and_the_start_heading():
    env = AdaptiveGaitEnv(terrain_world="flat", episode_seconds=5.0)
    r = run_trial(env, zero_policy(env), seconds=4.0, seed=3, randomize=True)
    assert r.duration == pytest.approx(4.0, abs=1e-9)
    assert r.t[-1] == pytest.approx(4.0, abs=1e-9) and len(r.t) == 201
    assert r.speed == pytest.approx(r.distance / r.duration)
    # The start heading is random (+-0.2 rad) and the heading hold keeps it: the robot walks
    # along it, so the drift across it stays small while world x alone would understate distance.
    assert r.distance > 0.8 and r.lateral_drift < 0.05 * r.distance
    assert not r.fell and r.max_joint_speed > 0


def test_a_fall_ends_the_trial_and_is_counted():
    env = AdaptiveGaitEnv(terrain_world="flat", episode_seconds=5.0)

    def shove(e):
        if e._steps == 5:
            e.sim.data.qvel[3] = 60.0  # a violent roll rate

    r = run_trial(env, zero_policy(env), seconds=4.0, seed=0, randomize=False, on_step=shove)
    assert r.fell and r.duration < 4.0


def test_row_summary_statistics():
    def trial(d, drift, fell=False):
        return TrialResult(
            distance=d,
            speed=d / 17.0,
            lateral_drift=drift,
            max_tilt_deg=5.0,
            fell=fell,
            duration=17.0,
            terrain_seed=None,
            ik_failures=0,
        )

    trials = [trial(4.0, 0.1), trial(6.0, 0.3, fell=True)]
    row = RowSummary.from_trials("x", "flat", trials, hip_height=0.17)
    assert row.distance_mean == pytest.approx(5.0)
    assert row.distance_std == pytest.approx(1.0)
    assert row.distance_min == 4.0 and row.falls == 1
    assert row.drift_ratio == pytest.approx(0.4 / 10.0)
    v = 5.0 / 17.0
    assert row.froude == pytest.approx(v * v / (GRAVITY * 0.17))
    assert np.isfinite(row.max_joint_speed)


def test_bootstrap_interval_of_the_mean():
    from quadctl.evaluation import bootstrap_ci

    assert bootstrap_ci([2.0] * 20) == (2.0, 2.0)
    rng = np.random.default_rng(0)
    sample = rng.normal(10.0, 1.0, 20)
    lo, hi = bootstrap_ci(sample)
    assert lo < sample.mean() < hi
    # Close to the normal-theory interval of the mean (the bootstrap's is a little narrower at n = 20).
    normal = 2 * 1.96 * sample.std(ddof=1) / np.sqrt(20)
    assert 0.75 * normal < hi - lo < 1.1 * normal
    assert bootstrap_ci(sample) == (lo, hi)  # seeded: a table regenerates to the same digits


def test_trials_report_leaving_the_terrain_completing_the_course_and_energy():
    from quadctl.envs import EnvConfig, TerrainConfig, make_env

    course = dict(world=None, kind="bumps", level=1, seeds=(7,), x_min=-1.0, half_width=1.0, pad=1.5)
    short = make_env(EnvConfig(terrain=TerrainConfig(x_max=2.5, finish=1.5, **course), episode_seconds=18.0))
    t = run_trial(short, zero_policy(short), seconds=17.0, seed=0, terrain_seed=7)
    assert not t.fell and t.distance > 3.5  # it walks past the end of its 3.5 m of terrain ...
    assert t.left_terrain and 5.0 < t.left_terrain_time < 17.0  # ... and the trial says when it left it
    # ... and where: the trunk crosses x = 2.5 m about 2.5 m from its start near x = 0
    assert 2.0 < t.left_terrain_distance < 3.0 and t.on_terrain_distance == t.left_terrain_distance
    assert t.completed is True  # and it crossed the finish line at 1.5 m
    assert t.energy > 0 and 0.5 < t.cost_of_transport < 20.0
    # The energy is the servos' work over every physics step of the trial (the simulation's meter,
    # on for the trial only), not a sample of the power once per policy step.
    assert t.energy == short.sim.work_abs and not short.sim.meter_work
    assert t.cost_of_transport == t.energy / (short.robot.total_mass * GRAVITY * t.distance)
    # A narrow course (0.5 m wide) and random starts: the finish line counts when crossed on the
    # course, not beside it after the trunk left the terrain at a side.
    narrow = dict(course, half_width=0.25)
    side = make_env(
        EnvConfig(terrain=TerrainConfig(x_max=8.0, finish=3.0, **narrow), episode_seconds=18.0, randomize=True)
    )
    early = run_trial(side, zero_policy(side), seconds=17.0, seed=0, terrain_seed=7)
    assert early.left_terrain and early.left_terrain_distance < 1.0 and early.distance > 4.0 and not early.fell
    assert early.completed is False  # it passed x = 3 m beside the course
    late = run_trial(side, zero_policy(side), seconds=17.0, seed=5, terrain_seed=7)
    assert late.left_terrain and late.left_terrain_distance > 4.0 and not late.fell
    assert late.completed is True  # it crossed x = 3 m on the course and left later
    long = make_env(EnvConfig(terrain=TerrainConfig(x_max=30.0, finish=25.0, **course), episode_seconds=18.0))
    stays = run_trial(long, zero_policy(long), seconds=17.0, seed=0, terrain_seed=7)
    assert not stays.left_terrain and stays.left_terrain_time is None and stays.completed is False
    assert stays.left_terrain_distance is None and stays.on_terrain_distance == stays.distance
    row = RowSummary.from_trials("Default gait", "bumps L1", [t, stays], hip_height=0.2)
    assert row.left_terrain == 1 and row.distance_mean == (t.distance + stays.distance) / 2
    assert row.on_terrain_distance_mean == (t.left_terrain_distance + stays.distance) / 2 < row.distance_mean
    flat = make_env(EnvConfig(terrain=TerrainConfig(world="flat"), episode_seconds=3.0))
    t = run_trial(flat, zero_policy(flat), seconds=2.0, seed=0)
    assert t.completed is None and not t.left_terrain  # a world file: no course, no terrain to leave


def test_evaluate_perturbations_rows_each_condition_against_its_nominal(tmp_path):
    import json

    from conftest import REPO_ROOT, load_script

    from quadctl.errors import UsageError

    script = load_script("training/evaluate_perturbations.py")
    out = tmp_path / "p.json"
    argv = [
        "--model", str(REPO_ROOT / "policies" / "adaptive_gait"), "--reference", "none",
        "--conditions", "latency 40 ms", "--trials", "2", "--seconds", "2",
        "--json", str(out), "--table", str(tmp_path / "p.md"),
    ]  # fmt: skip
    assert script.main(argv) == 0
    record = json.loads(out.read_text())
    rows = {(r["controller"], r["terrain"]): r for r in record["rows"]}
    controllers = ("Deployable RL", "Baseline", "Tuned fixed gait")
    assert set(rows) == {(c, k) for c in controllers for k in ("nominal", "latency 40 ms")}
    assert record["terrain_seeds"] == [20_000, 20_001]  # test seeds
    assert record["course_x_max"] == 25.0  # one course for every row, longer than the policies' 14 m
    # The tuned fixed gait is the searched gait of the level (4 by default), not the default gait.
    assert record["tuned_gait"] == str(REPO_ROOT / "gaits" / "search" / "bumps_L4.yaml")
    assert rows[("Tuned fixed gait", "nominal")]["distance_mean"] != rows[("Baseline", "nominal")]["distance_mean"]
    assert record["conditions"]["latency 40 ms"]["latency_steps"] == [2, 2]
    # The latency delays the policy's action (the controller's joint targets are not delayed): the
    # policy's row changes, the baseline's (always the zero action) cannot.
    assert (
        rows[("Deployable RL", "latency 40 ms")]["distance_mean"] != rows[("Deployable RL", "nominal")]["distance_mean"]
    )
    for fixed in ("Baseline", "Tuned fixed gait"):
        assert rows[(fixed, "latency 40 ms")]["distance_mean"] == rows[(fixed, "nominal")]["distance_mean"]
    for controller in controllers:
        nominal, late = rows[(controller, "nominal")], rows[(controller, "latency 40 ms")]
        share = record["share_of_nominal"]
        assert share[f"{controller} | nominal"] == pytest.approx(1.0)
        assert share[f"{controller} | latency 40 ms"] == pytest.approx(late["distance_mean"] / nominal["distance_mean"])
    assert "| Baseline | latency 40 ms |" in (tmp_path / "p.md").read_text()
    # --tuned-gait: 'none' drops the rows; a missing file is a usage error before anything runs.
    argv[argv.index("--conditions") + 1] = "nominal"
    assert script.main([*argv, "--tuned-gait", "none", "--no-baseline"]) == 0
    assert {r["controller"] for r in json.loads(out.read_text())["rows"]} == {"Deployable RL"}
    with pytest.raises(UsageError, match=r"--tuned-gait.*no such file"):
        script.main.__wrapped__([*argv, "--tuned-gait", str(tmp_path / "missing.yaml")])


def test_evaluate_suite_through_evaluate_py_writes_every_row(tmp_path):
    import json

    from conftest import REPO_ROOT, load_script

    script = load_script("training/evaluate.py")
    out = tmp_path / "suite.json"
    argv = [
        "--suite", "--kinds", "stairs_up", "--levels", "1", "2", "--trials", "2", "--seconds", "1",
        "--model", str(REPO_ROOT / "policies" / "adaptive_suite"),
        "--perceptive-model", str(REPO_ROOT / "policies" / "adaptive_suite_perceptive"),
        "--residual-model", str(REPO_ROOT / "policies" / "residual_suite"),
        "--suite-json", str(out), "--suite-table", str(tmp_path / "s.md"), "--suite-plot", str(tmp_path / "s.png"),
    ]  # fmt: skip
    assert script.main(argv) == 0
    record = json.loads(out.read_text())
    controllers = (
        "Default gait", "Tuned fixed gait", "CasADi gait", "Tuned fixed gait + footholds", "Residual RL",
        "Adaptive RL", "Perceptive adaptive RL",
    )  # fmt: skip
    assert [(r["controller"], r["level"]) for r in record["rows"]] == [(c, lv) for lv in (1, 2) for c in controllers]
    assert all(r["kind"] == "stairs_up" and r["trials"] == 2 for r in record["rows"])
    assert record["policies"] == {
        "Residual RL": str(REPO_ROOT / "policies" / "residual_suite" / "policy"),
        "Adaptive RL": str(REPO_ROOT / "policies" / "adaptive_suite" / "policy"),
        "Perceptive adaptive RL": str(REPO_ROOT / "policies" / "adaptive_suite_perceptive" / "policy"),
    }
    table = (tmp_path / "s.md").read_text()
    assert "| stairs_up | 2 | Perceptive adaptive RL |" in table and (tmp_path / "s.png").stat().st_size > 0
    # On two worker processes: the same rows (level 1 again), bitwise; an extra row of the
    # perceptive policy under another label repeats its rows.
    two = tmp_path / "suite_workers.json"
    argv_two = [a if a != str(out) else str(two) for a in argv]
    argv_two[argv_two.index("--levels") : argv_two.index("--trials")] = ["--levels", "1"]
    extra = ["--extra-model", f"Again={REPO_ROOT / 'policies' / 'adaptive_suite_perceptive'}"]
    assert script.main([*argv_two, "--workers", "2", *extra]) == 0
    rows_two = json.loads(two.read_text())["rows"]
    level_1 = [r for r in record["rows"] if r["level"] == 1]
    assert rows_two[:-1] == level_1
    assert rows_two[-1] == {**level_1[-1], "controller": "Again"}
    with pytest.raises(UsageError, match="the label is taken"):
        script.main.__wrapped__(
            [*argv_two, "--extra-model", f"CasADi gait={REPO_ROOT / 'policies' / 'adaptive_suite'}"]
        )


def test_suite_rows_run_on_the_split_and_seeds_asked_for():
    from quadctl.gait import GaitParams
    from quadctl.suite_report import RESET_SEED_START, suite_jobs

    gaits = {"Default gait": lambda kind, level: GaitParams()}
    _, test_jobs, _ = suite_jobs(["blocks"], [2], 3, 1.0, gaits, {})
    (job,) = test_jobs
    assert [s.terrain_seed for s in job.specs] == [20_000, 20_001, 20_002]
    assert [s.reset_seed for s in job.specs] == [RESET_SEED_START + i for i in range(3)]
    _, jobs, _ = suite_jobs(["blocks"], [2], 3, 1.0, gaits, {}, None, "validation", 100, 5100)
    (job,) = jobs
    assert [s.terrain_seed for s in job.specs] == [10_100, 10_101, 10_102]
    assert [s.reset_seed for s in job.specs] == [5100, 5101, 5102]
    assert job.env["terrain"]["seeds"] == {"start": 10_100, "count": 3}


def test_evaluate_suite_passes_the_split_and_seeds_through_and_records_them(tmp_path):
    import json

    from conftest import load_script

    script = load_script("training/evaluate_suite.py")
    out = tmp_path / "v.json"
    common = [
        "--model", "none", "--residual-model", "none", "--no-footholds", "--kinds", "blocks", "--levels", "4",
        "--trials", "2", "--seconds", "3",
        "--suite-table", str(tmp_path / "v.md"), "--suite-plot", str(tmp_path / "v.png"),
    ]  # fmt: skip
    argv = [*common, "--split", "validation", "--seed-offset", "100", "--reset-seed-start", "5100"]
    assert script.main([*argv, "--suite-json", str(out)]) == 0
    record = json.loads(out.read_text())
    assert (record["split"], record["seed_offset"], record["reset_seed_start"]) == ("validation", 100, 5100)
    test = tmp_path / "t.json"
    assert script.main([*common, "--suite-json", str(test)]) == 0
    default = json.loads(test.read_text())
    assert (default["split"], default["seed_offset"], default["reset_seed_start"]) == ("test", 0, 1000)
    # other terrains and starts: the tuned gait's trials differ
    tuned = [next(r for r in rec["rows"] if r["controller"] == "Tuned fixed gait") for rec in (record, default)]
    assert tuned[0]["distance_mean"] != tuned[1]["distance_mean"]


@pytest.mark.parametrize(
    ("script_path", "argv", "message"),
    [
        (
            "training/evaluate_suite.py",
            ["--model", "policies/residual_walk", "--residual-model", "none"],
            r"--model .*residual_walk/policy: a policy trained with action 'residual', no height scan; "
            r"allowed: a policy trained with action 'adaptive', no height scan",
        ),
        (
            "training/evaluate_suite.py",
            ["--model", "none", "--residual-model", "policies/adaptive_gait"],
            r"--residual-model .*adaptive_gait/policy: a policy trained with action 'adaptive'.*"
            r"allowed: a policy trained with action 'residual', no height scan",
        ),
        (
            "training/evaluate_suite.py",
            ["--model", "none", "--residual-model", "none", "--perceptive-model", "policies/adaptive_suite"],
            r"--perceptive-model .*adaptive_suite/policy: .* no height scan; "
            r"allowed: a policy trained with action 'adaptive', a height scan",
        ),
        (
            "training/evaluate.py",
            ["--model", "none", "--residual-model", "policies/adaptive_gait"],
            r"--residual-model .*adaptive_gait/policy: .*allowed: a policy trained with action 'residual'$",
        ),
    ],
)
def test_a_policy_of_another_kind_than_its_row_is_refused_before_any_trial(
    tmp_path, capsys, script_path, argv, message
):
    """A row's label says what kind of policy it holds: a policy of another kind given to its option
    is one line and status 2, before a trial runs or a file is written."""
    from conftest import REPO_ROOT, load_script

    argv = [a if not a.startswith("policies/") else str(REPO_ROOT / a) for a in argv]
    out = tmp_path / "out.json"
    argv += ["--trials", "1", "--seconds", "0.5"]  # short, should the check ever let it run
    if script_path.endswith("evaluate_suite.py"):
        argv += ["--no-footholds", "--kinds", "bumps", "--levels", "1", "--suite-json", str(out)]
        argv += ["--suite-table", str(tmp_path / "t.md"), "--suite-plot", str(tmp_path / "t.png")]
    else:
        argv += ["--json", str(out), "--plot", str(tmp_path / "xt.png")]
    assert load_script(script_path).main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and re.search(message, err[0]), err
    assert not out.exists()


def test_froude_numbers_use_the_robots_hip_height_whatever_the_gait():
    """Every row's Froude number divides by the robot's nominal hip height (0.17 m), not by the
    body height its gait walks at, so that rows of gaits that crouch compare with the rest."""
    from quadctl.envs.config import EnvConfig
    from quadctl.evaluation import evaluate_row, trial_specs
    from quadctl.gait import GaitParams

    low = EnvConfig(gait=GaitParams(body_height=0.13)).for_trials(1.0, world="flat")
    assert low.hip_height == 0.17
    row, trials = evaluate_row(low, None, trial_specs(None, 1, 0), 1.0, "low gait", "flat")
    v = trials[0].speed
    assert v > 0.05 and row.froude == pytest.approx(v * v / (GRAVITY * 0.17), rel=1e-12)
