"""benchmarks/bench.py: the measurements whose figures stand for targets compare what they say."""

from __future__ import annotations

import pytest
from conftest import load_script
from stable_baselines3 import PPO

from quadctl.sim import Simulation


def test_the_raw_replay_follows_the_batched_trajectories(monkeypatch):
    """The raw ``mj_step`` replay, in turns with the batched environment (chunks of 3 steps, the
    last one shorter), steps the physics the batched environment stepped: every member that did
    not reset ends in its replay's state, and a member whose physics differs from plain stepping
    by a nudge of 1e-12 m/s makes it raise."""
    bench = load_script("benchmarks/bench.py")
    batched, raw, share = bench.batched_vs_raw(4, "ppo", steps=7, chunk=3)
    assert batched > 0 and raw > 0 and 0 < share < 1
    step = Simulation.step

    def nudged(self, nstep=None):
        self.data.qvel[0] += 1e-12
        step(self, nstep)

    monkeypatch.setattr(Simulation, "step", nudged)
    with pytest.raises(RuntimeError, match="replay left its trajectory"):
        bench.batched_vs_raw(4, "ppo", steps=7, chunk=3)


def test_the_ppo_runs_take_turns_and_each_counts_its_own_steps_and_time(monkeypatch):
    """The PPO runs: one rollout each not timed, then rounds in a rotating order, whole rollouts
    per turn; each run's speed is its own timed steps over its own turns' wall time (a clock that
    one run advances by 1 s per 1000 steps and the other by 1 s per 250 steps)."""
    bench = load_script("benchmarks/bench.py")
    # The quick preset (4 environments x 256 steps per rollout), and the same with 128 steps.
    runs = [bench.PPORun("quick", 2048), bench.PPORun("quick", 1024, fixed_threads=True, overrides=(("n_steps", 128),))]
    calls, clock = [], [0.0]
    learn = PPO.learn

    def counted(self, total_timesteps, *args, **kwargs):
        calls.append((self.n_steps, total_timesteps))
        before = self.num_timesteps
        out = learn(self, total_timesteps, *args, **kwargs)
        clock[0] += (self.num_timesteps - before) / (1000.0 if self.n_steps == 256 else 250.0)
        return out

    monkeypatch.setattr(PPO, "learn", counted)
    monkeypatch.setattr(bench.time, "perf_counter", lambda: clock[0])
    speeds = bench.ppo_speeds(runs)  # rounds: 2, the second run's two rollouts
    assert calls == [(256, 1024), (128, 512), (256, 1024), (128, 512), (128, 512), (256, 1024)]
    assert speeds == pytest.approx([1000.0, 250.0], rel=1e-12)
