"""PPO training machinery, one module per concern:

=============================== ==========================================================
module                          what it holds
=============================== ==========================================================
``quadctl.training.config``     :class:`TrainConfig`, the presets (``presets/*.yaml``)
``quadctl.training.checkpoints`` writing, verifying and finding checkpoints; model loading
``quadctl.training.policies``   :class:`LoadedPolicy`, :func:`load_policy` (policy + its env)
``quadctl.training.callbacks``  the run's SB3 callbacks (curve, validation, checkpoints; torch threads per phase)
``quadctl.training.records``    run records: versions, command line, curve, session log
``quadctl.training.loop``       :func:`train`, the training VecEnv
``quadctl.training.distill``    DAgger: per-kind teachers distilled into one student
=============================== ==========================================================

``training/*.py`` are the command-line tools that wire these together.
"""

from quadctl.training.checkpoints import (
    latest_checkpoint,
    list_checkpoints,
    load_model,
    load_vec_normalize,
    newest_verified_checkpoint,
    save_checkpoint,
    verify_checkpoint,
)
from quadctl.training.config import TrainConfig, load_config, preset_names
from quadctl.training.loop import build_vec_env, train
from quadctl.training.policies import LoadedPolicy, TrainedPolicy, load_policy, read_run_config, require_policy_kind
from quadctl.training.records import command_line, package_versions

__all__ = [
    "LoadedPolicy",
    "TrainConfig",
    "TrainedPolicy",
    "build_vec_env",
    "command_line",
    "latest_checkpoint",
    "list_checkpoints",
    "load_config",
    "load_model",
    "load_policy",
    "load_vec_normalize",
    "newest_verified_checkpoint",
    "package_versions",
    "preset_names",
    "read_run_config",
    "require_policy_kind",
    "save_checkpoint",
    "train",
    "verify_checkpoint",
]
