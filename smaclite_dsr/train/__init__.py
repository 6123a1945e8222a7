"""The training loop and what it needs: configs, episode buffer, logger, checkpoints, evaluation, and a
run's policy restored from its folder (`load_policy`)."""
from smaclite_dsr.paths import known_trainers
from smaclite_dsr.train.config import (
                                       TrainConfig,
                                       load_run_config,
                                       parse_config,
                                       parse_set,
                                       resolve_config,
)
from smaclite_dsr.train.loop import Run, resolve_sight, run_dir_for, train
from smaclite_dsr.train.policy import Policy, load_policy

__all__ = ["Policy", "Run", "TrainConfig", "known_trainers", "load_policy", "load_run_config", "parse_config",
           "parse_set", "resolve_config", "resolve_sight", "run_dir_for", "train"]
