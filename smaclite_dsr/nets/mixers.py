"""The registry of mixers: a trainer file's `mixer` name -> the class and how it is built.

A mixer reads either the state (the Q-learning family's VDN and QMIX) or the entities (IM-Qatten's
attention QMIX and Qatten), as `catalogue.MIXERS` says; a learner offers the mixers that read what it
has (`catalogue.mixer_names(reads)`) and builds one with `build(name, dims, h)`, where `dims` are
the env's sizes and `h` any object with the mixer's hyperparameters as attributes (the learner's
config: mixing_embed_dim, hypernet_layers, hypernet_embed, attn_n_heads, softmax_mixing_weights).

Adding a mixer takes its module in `nets/`, one entry here and its name in `catalogue.MIXERS`; plus its
test.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from torch import nn

from smaclite_dsr.nets import catalogue
from smaclite_dsr.nets.attention_mixers import AttentionQMixer, QattenMixer
from smaclite_dsr.nets.qmix import QMixer
from smaclite_dsr.nets.vdn import VDNMixer


@dataclass(frozen=True)
class MixerDims:
    n_agents: int
    state_dim: int = 0
    """The state's length (state mixers)."""
    n_entities: int = 0
    entity_dim: int = 0
    """Entity slots and each slot's features (entity mixers)."""


@dataclass(frozen=True)
class MixerEntry:
    cls: type
    make: Callable[[MixerDims, Any], nn.Module]


MIXERS: dict[str, MixerEntry] = {
    "vdn": MixerEntry(VDNMixer, lambda d, h: VDNMixer()),
    "qmix": MixerEntry(QMixer, lambda d, h: QMixer(d.n_agents, d.state_dim, h.mixing_embed_dim,
                                                   h.hypernet_layers, h.hypernet_embed)),
    "attention_qmix": MixerEntry(AttentionQMixer, lambda d, h: AttentionQMixer(
        d.n_agents, d.entity_dim, h.mixing_embed_dim, h.hypernet_embed, h.attn_n_heads, h.softmax_mixing_weights)),
    "qatten": MixerEntry(QattenMixer, lambda d, h: QattenMixer(
        d.n_agents, d.n_entities, d.entity_dim, h.mixing_embed_dim, h.attn_n_heads, h.hypernet_embed)),
}
catalogue.same_names("mixer", MIXERS, catalogue.MIXERS)


def build(name: str, dims: MixerDims, h: Any) -> nn.Module:
    return MIXERS[name].make(dims, h)
