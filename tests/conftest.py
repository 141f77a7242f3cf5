"""Shared fixtures: the repository's own robot, loaded once per test session."""

from __future__ import annotations

import pytest

from quadctl.robot import Robot, load_robot


@pytest.fixture(scope="session")
def robot() -> Robot:
    return load_robot()
