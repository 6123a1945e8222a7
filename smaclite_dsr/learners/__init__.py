"""Losses and updates. No environments: learners see batches of tensors. `LEARNERS` (`learners.registry`)
names them for trainer files."""
from smaclite_dsr.learners.agent_inputs import Acting
from smaclite_dsr.learners.batch import EpisodeBatch
from smaclite_dsr.learners.im_qatten import ImQattenConfig, ImQattenLearner
from smaclite_dsr.learners.ppo import PPOConfig, PPOLearner
from smaclite_dsr.learners.q_learning import QLearner, QLearningConfig
from smaclite_dsr.learners.registry import LEARNERS, LearnerEntry

__all__ = ["Acting", "EpisodeBatch", "ImQattenConfig", "ImQattenLearner", "LEARNERS", "LearnerEntry", "PPOConfig",
           "PPOLearner", "QLearner", "QLearningConfig"]
