"""Losses and updates. No environments: learners see batches of tensors."""
from smaclite_dsr.learners.batch import EpisodeBatch
from smaclite_dsr.learners.im_qatten import ImQattenConfig, ImQattenLearner
from smaclite_dsr.learners.ppo import PPOConfig, PPOLearner
from smaclite_dsr.learners.agent_inputs import Acting
from smaclite_dsr.learners.q_learning import QLearner, QLearningConfig

LEARNERS = {"q_learning": (QLearner, QLearningConfig), "im_qatten": (ImQattenLearner, ImQattenConfig),
            "ppo": (PPOLearner, PPOConfig)}
"""learner name (a trainer file's `learner`) -> (class, its hyperparameter dataclass)."""

__all__ = ["Acting", "EpisodeBatch", "ImQattenConfig", "ImQattenLearner", "LEARNERS", "PPOConfig", "PPOLearner",
           "QLearner", "QLearningConfig"]
