"""Torch modules: agent networks, mixers and critics. No environments, no sight controllers. Each kind
of part is chosen by name from its registry: `AGENTS`, `CRITICS`, `MIXERS` (`nets.mixers`)."""
from smaclite_dsr.nets.agents import AGENTS, GRUAgent, MLPAgent
from smaclite_dsr.nets.critics import CRITICS, ObservationCritic, StateCritic
from smaclite_dsr.nets.mixers import MIXERS, MixerDims
from smaclite_dsr.nets.qmix import QMixer
from smaclite_dsr.nets.vdn import VDNMixer

__all__ = ["AGENTS", "CRITICS", "GRUAgent", "MIXERS", "MixerDims", "MLPAgent", "ObservationCritic", "QMixer",
           "StateCritic", "VDNMixer"]
