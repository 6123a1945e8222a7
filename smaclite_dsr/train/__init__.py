"""The training loop and what it needs: configs, episode buffer, logger, checkpoints, evaluation."""
from smaclite_dsr.train.config import (TrainConfig, known_trainers, load_run_config, parse_config, parse_set,
                                       resolve_config)
from smaclite_dsr.train.loop import Run, resolve_sight, run_dir_for, train

__all__ = ["Run", "TrainConfig", "known_trainers", "load_run_config", "parse_config", "parse_set", "resolve_config",
           "resolve_sight", "run_dir_for", "train"]
