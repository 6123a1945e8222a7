"""The registry of learners: a trainer file's `learner` name -> the learner class and its
hyperparameter dataclass (EPyMARL's `le_REGISTRY`, with each learner's config in its entry).

The config reader (`train.config`) reads a trainer file's fields into `config`, the loop builds
`cls.from_env_info(config, env_info, device)`. The class is named by an entry point ("module:Class", as
gymnasium's registry names an env) and imported at its first use, so that reading and checking a config
loads no torch. Adding a learner takes its module in `learners/` (the class with `from_env_info`, `act`,
`train`, `state_dict`, `load_state_dict`), its config dataclass with `check()` in `configs`, and one entry
here; plus a trainer file in `trainers/` and its test.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass

from smaclite_dsr.learners.configs import ImQattenConfig, PPOConfig, QLearningConfig


@dataclass(frozen=True)
class LearnerEntry:
    entry_point: str
    """"module:Class" of the learner."""
    config: type
    """Its hyperparameter dataclass."""

    @property
    def cls(self) -> type:
        """The learner class, imported the first time it is asked for (with torch)."""
        module, name = self.entry_point.split(":")
        return getattr(importlib.import_module(module), name)


LEARNERS: dict[str, LearnerEntry] = {
    "q_learning": LearnerEntry("smaclite_dsr.learners.q_learning:QLearner", QLearningConfig),
    "im_qatten": LearnerEntry("smaclite_dsr.learners.im_qatten:ImQattenLearner", ImQattenConfig),
    "ppo": LearnerEntry("smaclite_dsr.learners.ppo:PPOLearner", PPOConfig),
}
"""learner name (a trainer file's `learner`) -> (entry point of the class, its hyperparameter dataclass)."""
