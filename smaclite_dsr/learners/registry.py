"""The registry of learners: a trainer file's `learner` name -> the learner class and its
hyperparameter dataclass (EPyMARL's `le_REGISTRY`, with the config beside the class).

The config reader (`train.config`) reads a trainer file's fields into `config`, the loop builds
`cls.from_env_info(config, env_info, device)`. Adding a learner takes its module in `learners/`
(the class with `from_env_info`, `act`, `train`, `state_dict`, `load_state_dict`, and its config
dataclass with `check()`) and one entry here; plus a trainer file in `trainers/` and its test.
"""
from __future__ import annotations

from typing import NamedTuple

from smaclite_dsr.learners.im_qatten import ImQattenConfig, ImQattenLearner
from smaclite_dsr.learners.ppo import PPOConfig, PPOLearner
from smaclite_dsr.learners.q_learning import QLearner, QLearningConfig


class LearnerEntry(NamedTuple):
    cls: type
    config: type


LEARNERS: dict[str, LearnerEntry] = {
    "q_learning": LearnerEntry(QLearner, QLearningConfig),
    "im_qatten": LearnerEntry(ImQattenLearner, ImQattenConfig),
    "ppo": LearnerEntry(PPOLearner, PPOConfig),
}
"""learner name (a trainer file's `learner`) -> (class, its hyperparameter dataclass)."""
