"""The terrain curriculum: the promotion rule, and environments that follow it."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from quadctl.envs import EnvConfig, make_env
from quadctl.envs.curriculum import Curriculum, CurriculumState
from quadctl.errors import ConfigError, UnknownNameError
from quadctl.suite import curriculum_terrain

CUR = Curriculum(kinds=("stairs_up", "slopes"), max_level=5, start_level=2)


def _state(level: int) -> CurriculumState:
    return CurriculumState({"stairs_up": level, "slopes": level}, kind="stairs_up")


@pytest.mark.parametrize(
    ("distance", "expected"),
    [
        (4.1, 3),  # more than half the 8 m segment: promoted
        (3.9, 2),  # between the thresholds: stays
        (2.9, 1),  # under half of what the gait covers (6 m): demoted
    ],
)
def test_promotion_and_demotion_follow_the_distance(distance, expected):
    s = _state(2)
    s.end_episode(CUR, distance, segment=8.0, gait_distance=6.0, rng=np.random.default_rng(0))
    assert s.levels["stairs_up"] == expected and s.levels["slopes"] == 2  # only the episode's kind moves


def test_no_level_below_zero_and_the_top_sends_robots_to_random_levels():
    s = _state(0)
    s.end_episode(CUR, 0.0, 8.0, 6.0, np.random.default_rng(0))
    assert s.levels["stairs_up"] == 0
    landed = set()
    for seed in range(40):
        s = _state(5)
        s.end_episode(CUR, 9.0, 8.0, 6.0, np.random.default_rng(seed))
        landed.add(s.levels["stairs_up"])
    assert landed <= set(range(6)) and len(landed) >= 4  # spread over the levels, not stuck at the top


def test_start_levels_and_kinds_are_drawn_from_their_ranges():
    rng = np.random.default_rng(1)
    starts = [CurriculumState.start(CUR, rng).levels["slopes"] for _ in range(50)]
    assert set(starts) == {0, 1, 2}
    s = CurriculumState.start(CUR, rng)
    kinds = {s.next_episode(CUR, rng)[0] for _ in range(30)}
    assert kinds == {"stairs_up", "slopes"}


def test_weights_set_how_often_each_kind_is_drawn():
    kinds = ("bumps", "stairs_up", "slopes")
    weighted = Curriculum(kinds=kinds, weights=(1.0, 3.0, 0.0))
    rng = np.random.default_rng(7)
    draws = [weighted.draw_kind(rng) for _ in range(4000)]
    assert "slopes" not in draws  # weight 0: never
    share = draws.count("stairs_up") / len(draws)
    assert abs(share - 0.75) < 0.03  # 3 in 4 (binomial std 0.007)
    # Without weights the draw is the uniform one it always was (the same random numbers).
    plain = Curriculum(kinds=kinds)
    a, b = np.random.default_rng(11), np.random.default_rng(11)
    assert [plain.draw_kind(a) for _ in range(50)] == [kinds[int(b.integers(3))] for _ in range(50)]
    # Written only when set, and read back.
    assert "weights" not in plain.to_dict()
    assert Curriculum(**weighted.to_dict()) == weighted


@pytest.mark.parametrize(
    "weights",
    [(1.0,), (1.0, -1.0), (0.0, 0.0), "12", (1.0, float("nan"))],
    ids=["one-for-two-kinds", "negative", "all-zero", "a-string", "nan"],
)
def test_bad_weights_are_refused(weights):
    with pytest.raises(ConfigError, match="weights"):
        Curriculum(kinds=("bumps", "slopes"), weights=weights)


def test_a_kind_twice_is_refused():
    with pytest.raises(ConfigError, match="each kind at most once"):
        Curriculum(kinds=("bumps", "bumps"))


def test_curriculum_settings_are_validated():
    with pytest.raises(UnknownNameError, match="terrain kind 'lava'"):
        Curriculum(kinds=("lava",))
    with pytest.raises(ConfigError, match="start_level"):
        Curriculum(max_level=3, start_level=4)
    with pytest.raises(ConfigError, match="curriculum"):
        EnvConfig().replace(terrain_curriculum=CUR)  # on a world file: nothing to swap


def test_an_environment_walks_its_curriculum():
    config = EnvConfig(terrain=curriculum_terrain(CUR), episode_seconds=1.0, randomize=True)
    env = make_env(config)
    seen = []
    demotions = 0
    env.reset(seed=3)
    for episode in range(12):
        kind = env.terrain.spec.kind
        assert kind in CUR.kinds and env.terrain.spec.level == env.terrain.curriculum.levels[kind]
        before = env.terrain.curriculum.levels[kind]
        done, steps = False, 0
        while not done:
            if episode % 3 == 2 and steps == 1:  # tip it over: a fall, walked ~0 m
                env.sim.data.qpos[3:7] = (np.cos(0.6), np.sin(0.6), 0.0, 0.0)
                env.sim.data.qvel[:] = 0.0
            _, _, terminated, truncated, info = env.step(np.zeros(16, dtype=np.float32))
            done, steps = terminated or truncated, steps + 1
        seen.append((info["terrain_kind"], info["terrain_level"]))
        assert seen[-1] == (kind, before)
        env.reset()
        after = env.terrain.curriculum.levels[kind]
        if episode % 3 == 2:
            assert terminated and after == max(before - 1, 0)  # the fall demotes
            demotions += after < before
        else:
            # 1 s at the nominal gait speed: less than half the 8 m segment, about the gait's own
            # distance: neither promoted nor demoted.
            assert truncated and after == before
    assert {k for k, _ in seen} == set(CUR.kinds)
    assert demotions >= 1


def test_the_demotion_distance_is_the_controllers_nominal_gait_over_the_episode():
    from quadctl.robot import load_robot
    from quadctl.robots import RobotDataMissingError

    terrain = curriculum_terrain(CUR)
    by_seconds = make_env(EnvConfig(terrain=terrain, episode_seconds=2.0))
    by_steps = make_env(EnvConfig(terrain=terrain, episode_steps=100))  # 100 steps of 0.02 s
    assert by_steps.max_episode_steps == by_seconds.max_episode_steps == 100
    assert by_steps.terrain.gait_distance == by_seconds.terrain.gait_distance == 0.3 * 2.0  # 0.3 m/s
    try:
        load_robot("go1")
    except RobotDataMissingError:
        pytest.skip("example-robot-data is not installed (pip install quadctl[robots])")
    go1 = make_env(EnvConfig(robot="go1", terrain=terrain, episode_steps=100))
    speed = go1.controller.nominal_params.nominal_speed()  # Go1's own gait, scaled from quadctl's
    assert speed > 0.4 and go1.terrain.gait_distance == speed * 2.0


def test_select_checkpoint_validates_a_curriculum_run_on_each_of_its_kinds(tmp_path):
    import json

    from conftest import load_script

    from quadctl.training import TrainConfig, train

    config = TrainConfig(
        # Courses 0.1 m wide: starts perturbed by up to 0.2 m sideways leave them in most trials.
        env=EnvConfig(terrain=replace(curriculum_terrain(CUR), half_width=0.05), episode_seconds=1.0, randomize=True),
        total_timesteps=512,
        n_envs=2,
        n_steps=256,
        batch_size=256,
        n_epochs=1,
        checkpoint_every=512,
        eval_every=512,
        eval_terrain_seeds=(10_000,),
        eval_seconds=0.5,
        net_arch=(16, 16),
    )
    run_dir = tmp_path / "cur"
    train(config, run_dir, progress_bar=False)
    # The run logged where its robots were: each kind's mean level, within the curriculum's levels.
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    (events,) = (run_dir / "tensorboard").rglob("events.out.tfevents.*")
    log = EventAccumulator(str(events))
    log.Reload()
    for kind in CUR.kinds:
        values = [e.value for e in log.Scalars(f"curriculum/{kind}_level")]
        assert values and all(0.0 <= v <= CUR.max_level for v in values)
    select = load_script("training/select_checkpoint.py")
    assert select.main([str(run_dir), "--trials", "2", "--seconds", "0.5"]) == 0
    record = json.loads((run_dir / "selection.json").read_text())
    labels = ["validation stairs_up L3", "validation slopes L3"]
    assert record["validation_terrains"] == labels
    (row,) = record["rows"]
    assert sorted(row["per_terrain"]) == sorted(labels)
    parts = row["per_terrain"].values()
    assert row["trials"] == 4 and row["falls"] == sum(p["falls"] for p in parts)
    # Trials that left the terrain are reported in total, not counted by the rule.
    assert row["left_terrain"] == sum(p["left_terrain"] for p in parts) > 0
    assert row["distance_mean"] == pytest.approx(np.mean([p["distance_mean"] for p in parts]))


def test_the_training_log_reads_each_kinds_mean_level_through_any_vec_env():
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from quadctl.envs.batched import BatchedWalkVecEnv
    from quadctl.envs.curriculum import mean_levels
    from quadctl.training.callbacks import curriculum_states

    assert np.isnan(list(mean_levels([None, None], CUR.kinds).values())).all()
    states = [CurriculumState({"stairs_up": 1, "slopes": 4}), None, CurriculumState({"stairs_up": 2, "slopes": 0})]
    assert mean_levels(states, CUR.kinds) == {"stairs_up": 1.5, "slopes": 2.0}
    config = EnvConfig(terrain=curriculum_terrain(CUR), episode_seconds=1.0, randomize=True)
    batched = BatchedWalkVecEnv(config, 3, n_threads=1)
    single = DummyVecEnv([lambda: make_env(config) for _ in range(3)])
    levels = []
    for venv in (batched, single):
        venv.seed(11)
        wrapped = VecNormalize(venv)
        wrapped.reset()
        states = curriculum_states(wrapped)
        assert len(states) == 3 and all(isinstance(s, CurriculumState) for s in states)
        levels.append([s.levels for s in states])
    assert levels[0] == levels[1]  # the same members, whichever VecEnv steps them
    batched.close()
