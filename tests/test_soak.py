"""Soak: random actions on the hardest terrain never raise and never produce NaN."""

from __future__ import annotations

import pytest

from benchmarks.soak import soak


def _check(result, steps):
    assert result["exceptions"] == 0
    assert result["non_finite_obs"] == 0 and result["non_finite_reward"] == 0
    assert result["steps"] == steps
    assert result["episodes"] >= 1  # random actions do fall over; each fall is an episode end


def test_short_soak_on_the_hardest_level():
    _check(soak(3_000, seed=1), 3_000)


@pytest.mark.slow
def test_soak_200k_steps_on_the_hardest_level():
    _check(soak(200_000, seed=0), 200_000)
