"""Property-based tests (Hypothesis) of the configuration and action boundaries: every valid value
round-trips through ``to_dict``/``from_dict`` (and YAML), and every wrong kind (a bool, a string, a
NaN or an infinity, a float for an integer, an unknown key) is refused with a typed error naming
the field. Few examples each and no deadline: the machine is shared with training runs."""

from __future__ import annotations

import math
from dataclasses import fields

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from quadctl.commands import COMMAND_COMPONENTS, CommandError, CommandRanges
from quadctl.controller import AdaptiveController
from quadctl.envs.config import EnvConfig, TerrainConfig
from quadctl.errors import ActionError, ConfigError
from quadctl.gait import GAIT_FIELD_RANGES, GAIT_PATTERNS, PARAM_NAMES, GaitParams, GaitRanges
from quadctl.training import TrainConfig

FAST = settings(max_examples=25, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow])

# ---------------------------------------------------------------------------------------------- wrong kinds
NAN_INF = st.sampled_from([math.nan, math.inf, -math.inf])
NUMERIC_TEXT = st.one_of(st.floats(allow_nan=False, allow_infinity=False).map(str), st.integers().map(str))
#: Never a number to quadctl.
NOT_A_NUMBER = st.one_of(st.booleans(), NUMERIC_TEXT, st.none(), st.lists(st.floats(0, 1), min_size=1, max_size=3))
#: Never a float field's value.
BAD_FLOAT = st.one_of(NOT_A_NUMBER, NAN_INF)
#: Never an integer field's value: those, and any float (2.0 included: a float seed is an error).
BAD_INT = st.one_of(BAD_FLOAT, st.floats(allow_nan=False, allow_infinity=False))


def _refused(make, field: str) -> ConfigError:
    with pytest.raises(ConfigError) as info:
        make()
    assert info.value.field == field, str(info.value)
    assert f"{field} = " in str(info.value) and "allowed: " in str(info.value)
    return info.value


def _yaml_round_trip(d: dict) -> dict:
    return yaml.safe_load(yaml.safe_dump(d, sort_keys=False))


# ---------------------------------------------------------------------------------------------- GaitParams
@st.composite
def gait_params(draw) -> GaitParams:
    values = {}
    for name, (low, high, _, low_open) in GAIT_FIELD_RANGES.items():
        if name == "duty_factor" and draw(st.booleans()):
            continue  # the pattern's
        values[name] = draw(st.floats(low, high, exclude_min=low_open))
    return GaitParams(**values, pattern=draw(st.sampled_from(list(GAIT_PATTERNS))))


@FAST
@given(gait_params())
def test_gait_params_round_trip(params):
    assert GaitParams.from_dict(params.to_dict()) == params
    assert GaitParams.from_dict(_yaml_round_trip(params.to_dict())) == params
    assert GaitParams.from_array(params.as_array(), params.duty_factor, params.pattern) == params


@FAST
@given(st.sampled_from(list(GAIT_FIELD_RANGES)), st.data())
def test_gait_params_refuse_wrong_kinds_and_values_out_of_range(name, data):
    low, high, _, _ = GAIT_FIELD_RANGES[name]
    outside = st.one_of(st.floats(max_value=low, exclude_max=name not in ("step_height", "body_height")),
                        st.floats(min_value=high, exclude_min=True))  # fmt: skip
    bad = data.draw(st.one_of(BAD_FLOAT.filter(lambda v: not (name == "duty_factor" and v is None)), outside))
    error = _refused(lambda: GaitParams.from_dict({name: bad}), name)
    assert error.owner == "GaitParams"


@FAST
@given(st.text(min_size=1).filter(lambda k: k not in {f.name for f in fields(GaitParams)}))
def test_gait_params_refuse_unknown_keys_listing_the_valid_ones(key):
    error = _refused(lambda: GaitParams.from_dict({key: 0.05}), key)
    assert all(f.name in error.allowed for f in fields(GaitParams))


# ---------------------------------------------------------------------------------------------- TrainConfig
TRAIN_INTS = (
    "total_timesteps",
    "n_envs",
    "n_steps",
    "batch_size",
    "n_epochs",
    "checkpoint_every",
    "eval_every",
    "seed",
)
TRAIN_FLOATS = ("learning_rate", "gamma", "gae_lambda", "clip_range", "ent_coef", "log_std_init", "eval_seconds")


@st.composite
def train_configs(draw) -> TrainConfig:
    n_envs = draw(st.integers(1, 16))
    n_steps = draw(st.integers(1, 512))
    total = n_envs * n_steps
    batch = draw(st.sampled_from([d for d in range(1, min(total, 4096) + 1) if total % d == 0]))
    env = EnvConfig(
        action=draw(st.sampled_from(["adaptive", "residual"])),
        terrain=TerrainConfig(world=None, seeds=tuple(draw(st.lists(st.integers(0, 9_999), min_size=1, max_size=4)))),
        episode_seconds=draw(st.floats(0.5, 100.0)),
        randomize=draw(st.booleans()),
    )
    return TrainConfig(
        env=env,
        total_timesteps=draw(st.integers(1, 10**9)),
        seed=draw(st.integers(0, 2**31 - 1)),
        n_envs=n_envs,
        vec_env=draw(st.sampled_from(["dummy", "subproc", "batched"])),
        threads=draw(st.none() | st.integers(1, 256)),
        learning_rate=draw(st.floats(0.0, 1.0, exclude_min=True)),
        n_steps=n_steps,
        batch_size=batch,
        n_epochs=draw(st.integers(1, 50)),
        gamma=draw(st.floats(0.0, 1.0, exclude_min=True)),
        gae_lambda=draw(st.floats(0.0, 1.0)),
        clip_range=draw(st.floats(0.0, 1.0, exclude_min=True)),
        ent_coef=draw(st.floats(0.0, 1.0)),
        net_arch=tuple(draw(st.lists(st.integers(1, 512), min_size=1, max_size=4))),
        log_std_init=draw(st.floats(-10.0, 10.0)),
        checkpoint_every=draw(st.integers(1, 10**7)),
        eval_every=draw(st.integers(1, 10**7)),
        eval_terrain_seeds=tuple(draw(st.lists(st.integers(10_000, 19_999), min_size=1, max_size=4))),
        eval_seconds=draw(st.floats(0.01, 100.0)),
    )


@FAST
@given(train_configs())
def test_train_config_round_trips(config):
    assert TrainConfig.from_dict(config.to_dict()) == config
    assert TrainConfig.from_dict(_yaml_round_trip(config.to_dict())) == config


@FAST
@given(st.sampled_from(TRAIN_INTS), BAD_INT)
def test_train_config_refuses_wrong_kinds_of_integers(name, bad):
    _refused(lambda: TrainConfig.from_dict({name: bad}), name)


@FAST
@given(st.sampled_from(TRAIN_FLOATS), BAD_FLOAT)
def test_train_config_refuses_wrong_kinds_of_numbers(name, bad):
    _refused(lambda: TrainConfig.from_dict({name: bad}), name)


@FAST
@given(st.sampled_from(["net_arch", "eval_terrain_seeds"]), st.one_of(NUMERIC_TEXT, st.lists(BAD_INT, min_size=1)))
def test_train_config_refuses_lists_that_are_not_integers(name, bad):
    with pytest.raises(ConfigError, match=rf"TrainConfig\.{name}"):
        TrainConfig.from_dict({name: bad})


@FAST
@given(st.text(min_size=1).filter(lambda k: k not in {f.name for f in fields(TrainConfig)}))
def test_train_config_refuses_unknown_keys_listing_the_valid_ones(key):
    error = _refused(lambda: TrainConfig.from_dict({key: 1}), key)
    assert all(f.name in error.allowed for f in fields(TrainConfig))


# ---------------------------------------------------------------------------------------------- EnvConfig
@st.composite
def env_configs(draw) -> EnvConfig:
    if draw(st.booleans()):
        terrain = TerrainConfig(world=draw(st.sampled_from(["flat", "train"])))
    else:
        seeds = tuple(draw(st.lists(st.integers(0, 29_999), min_size=1, max_size=5)))
        terrain = TerrainConfig(world=None, seeds=seeds, level=draw(st.integers(0, 5)))
    return EnvConfig(
        action=draw(st.sampled_from(["adaptive", "residual"])),
        observation=draw(st.sampled_from(["reference", "local"])),
        terrain=terrain,
        gait=draw(st.none() | gait_params()),
        residual_scale=draw(st.floats(0.0, 0.1)),
        policy_dt=draw(st.sampled_from([0.01, 0.02, 0.04])),
        episode_seconds=draw(st.floats(0.1, 1000.0)),
        episode_steps=draw(st.none() | st.integers(1, 10_000)),
        settle_steps=draw(st.integers(0, 1000)),
        randomize=draw(st.booleans()),
    )


@FAST
@given(env_configs())
def test_env_config_round_trips(config):
    assert EnvConfig.from_dict(config.to_dict()) == config
    assert EnvConfig.from_dict(_yaml_round_trip(config.to_dict())) == config


ENV_FLOATS = ("residual_scale", "policy_dt", "episode_seconds")
ENV_INTS = ("settle_steps", "episode_steps")


@FAST
@given(st.sampled_from(ENV_FLOATS + ENV_INTS), st.data())
def test_env_config_refuses_wrong_kinds(name, data):
    bad = data.draw(BAD_INT if name in ENV_INTS else BAD_FLOAT)
    if bad is None and name == "episode_steps":
        bad = True  # None is its default (no step limit)
    _refused(lambda: EnvConfig.from_dict({name: bad}), name)


@FAST
@given(st.one_of(st.text(), st.integers(), st.none()))
def test_env_config_refuses_a_flag_that_is_not_a_bool(bad):
    _refused(lambda: EnvConfig.from_dict({"randomize": bad}), "randomize")


@FAST
@given(st.text(min_size=1).filter(lambda k: k not in {f.name for f in fields(EnvConfig)}))
def test_env_config_refuses_unknown_keys(key):
    _refused(lambda: EnvConfig.from_dict({key: 1}), key)


# ---------------------------------------------------------------------------------------------- commands
INTERVAL = st.tuples(st.floats(-5.0, 0.0), st.floats(0.0, 5.0))


@FAST
@given(INTERVAL, INTERVAL, INTERVAL)
def test_command_ranges_round_trip_and_accept_what_they_contain(vx, vy, yaw):
    ranges = CommandRanges(vx=vx, vy=vy, yaw_rate=yaw)
    again = CommandRanges(**{k: list(getattr(ranges, k)) for k in COMMAND_COMPONENTS})
    assert again == ranges
    command = ranges.check(vx[1], np.float64(vy[0]), 0)  # the ends themselves, a NumPy scalar, an int
    assert command == (vx[1], vy[0], 0.0) and all(type(v) is float for v in command)


@FAST
@given(st.sampled_from(COMMAND_COMPONENTS), st.one_of(NOT_A_NUMBER, NAN_INF, st.floats(0.0, 5.0, exclude_min=True)))
def test_command_ranges_refuse_wrong_kinds_and_intervals_without_zero(name, bad):
    # A wrong kind as one end, or an interval whose low end is above zero.
    interval = (bad, 1.0) if not isinstance(bad, float) or not math.isfinite(bad) else (bad, bad + 1.0)
    _refused(lambda: CommandRanges(**{name: interval}), name)


@FAST
@given(st.integers(0, 2), st.one_of(NOT_A_NUMBER, NAN_INF, st.floats(2.0, 1e9)))
def test_commands_of_the_wrong_kind_or_out_of_range_are_refused(index, bad):
    values = [0.0, 0.0, 0.0]
    values[index] = bad
    with pytest.raises(CommandError, match=rf"command {COMMAND_COMPONENTS[index]} = .* allowed: a finite number") as e:
        CommandRanges().check(*values)
    assert isinstance(e.value, ActionError)


# ---------------------------------------------------------------------------------------------- controller actions
ACTION_FLOAT = st.floats(-1e6, 1e6)


@FAST
@given(st.lists(ACTION_FLOAT, min_size=4, max_size=4), st.lists(ACTION_FLOAT, min_size=12, max_size=12))
def test_actions_are_clamped_to_the_ranges(robot, deltas, residuals):
    c = AdaptiveController(robot)
    c.apply_action(np.array(deltas), np.array(residuals).reshape(4, 3))
    ranges = GaitRanges()
    values = c.params.as_array()
    assert np.all(values >= ranges.lows()) and np.all(values <= ranges.highs())
    assert np.all(np.abs(c.residuals) <= c.residual_scale)
    out = c.step(0.02, [0.0, 0.0, 0.0])
    assert np.all(np.isfinite(out.q_target))


BAD_ELEMENT = st.one_of(st.booleans(), NUMERIC_TEXT, st.none(), NAN_INF)


@FAST
@given(st.sampled_from(["param_deltas", "residuals"]), st.data())
def test_actions_holding_a_non_number_are_refused_and_change_nothing(robot, which, data):
    c = AdaptiveController(robot)
    c.apply_action([0.001, 0.0, 0.0, 0.0], [0.001] * 12)
    before = (c.params, c.residuals.tolist())
    size = 4 if which == "param_deltas" else 12
    values: list = data.draw(st.lists(st.floats(-0.01, 0.01), min_size=size, max_size=size))
    values[data.draw(st.integers(0, size - 1))] = data.draw(BAD_ELEMENT)
    if data.draw(st.booleans()):
        values = (
            np.array(values, dtype=object) if which == "param_deltas" else np.array(values, dtype=object).reshape(4, 3)
        )
    with pytest.raises(ActionError, match=which):
        c.apply_action(values, None) if which == "param_deltas" else c.apply_action(None, values)
    assert (c.params, c.residuals.tolist()) == before


@FAST
@given(st.one_of(NUMERIC_TEXT, st.lists(BAD_ELEMENT, min_size=3, max_size=3), st.lists(ACTION_FLOAT, max_size=2)))
def test_measured_attitudes_that_are_not_three_numbers_are_refused(robot, bad):
    c = AdaptiveController(robot)
    with pytest.raises(ActionError, match="body_rpy must be 3 finite angles"):
        c.step(0.02, bad)


def test_the_parameter_names_match_the_gait_fields():
    assert set(PARAM_NAMES) <= set(GAIT_FIELD_RANGES)


_finite = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)


@settings(max_examples=300, deadline=None)
@given(packed=st.lists(_finite, min_size=65, max_size=65), rotation=st.lists(_finite, min_size=9, max_size=9))
def test_one_proprio_row_is_bitwise_the_row_of_the_batched_rows(packed, rotation):
    """The single environment and the runner build the "proprio" entries one reading at a time
    (proprio_row), the batched environment N at a time (proprio_rows): the same bits, -0.0 included."""
    from quadctl.envs.walk import proprio_row, proprio_rows

    p, r = np.array(packed), np.array(rotation).reshape(3, 3)
    one, batched = proprio_row(p, r), proprio_rows(p[None], r[None])[0]
    assert one.tobytes() == batched.tobytes()
