"""Torch modules: agent networks and mixers. No environments, no sight controllers."""
from smaclite_dsr.nets.agents import AGENTS, GRUAgent, MLPAgent
from smaclite_dsr.nets.qmix import QMixer
from smaclite_dsr.nets.vdn import VDNMixer

__all__ = ["AGENTS", "GRUAgent", "MLPAgent", "QMixer", "VDNMixer"]
