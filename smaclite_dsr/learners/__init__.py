"""Losses and updates. No environments: learners see batches of tensors."""
from smaclite_dsr.learners.batch import EpisodeBatch
from smaclite_dsr.learners.q_learning import Acting, QLearner, QLearningConfig

LEARNERS = {"q_learning": (QLearner, QLearningConfig)}
"""learner name (a trainer file's `learner`) -> (class, its hyperparameter dataclass)."""

__all__ = ["Acting", "EpisodeBatch", "LEARNERS", "QLearner", "QLearningConfig"]
