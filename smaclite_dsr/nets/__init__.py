"""Torch modules: agent networks, mixers and critics. No environments, no sight controllers."""
from smaclite_dsr.nets.agents import AGENTS, GRUAgent, MLPAgent
from smaclite_dsr.nets.critics import CRITICS, ObservationCritic, StateCritic
from smaclite_dsr.nets.qmix import QMixer
from smaclite_dsr.nets.vdn import VDNMixer

__all__ = ["AGENTS", "CRITICS", "GRUAgent", "MLPAgent", "ObservationCritic", "QMixer", "StateCritic", "VDNMixer"]
