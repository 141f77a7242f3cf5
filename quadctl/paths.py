"""Locations of the repository's model files.

quadctl is installed editable (``pip install -e .``) from its repository, so the robot and world
descriptions are read from ``models/`` and ``urdf/`` beside the package.
"""

from __future__ import annotations

from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
MODELS_DIR = REPO_ROOT / "models"
URDF_PATH = REPO_ROOT / "urdf" / "quadruped.urdf"
ROBOT_MJCF_PATH = MODELS_DIR / "robot.xml"
WORLD_FLAT_PATH = MODELS_DIR / "world_flat.xml"
WORLD_TRAIN_PATH = MODELS_DIR / "world_train.xml"
