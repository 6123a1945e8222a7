"""The names a trainer file may give its networks, without torch: a config is checked against these
before torch loads, so a misspelt `mixer` or `agent` is answered at once.

Each torch registry (`agents.AGENTS`, `critics.CRITICS`, `mixers.MIXERS`) has exactly these keys; it says
so at its import (`same_names`), so the two cannot drift apart.
"""
from __future__ import annotations

from typing import Iterable

AGENTS = ("gru", "mlp")
"""Agent networks: gru (EPyMARL's use_rnn: True) or mlp."""
CRITICS = ("ac_critic", "cv_critic")
"""EPyMARL's `critic_type` names: a critic of each agent's observation, or of the state."""
MIXERS = {"vdn": "state", "qmix": "state", "attention_qmix": "entities", "qatten": "entities"}
"""Mixer name -> what it reads: the state (the Q-learning family's VDN and QMIX) or the entities
(IM-Qatten's attention QMIX and Qatten)."""


def mixer_names(reads: str) -> list[str]:
    """The mixers that read `reads` (state or entities), in the catalogue's order."""
    return [name for name, r in MIXERS.items() if r == reads]


def same_names(kind: str, registry: Iterable[str], names: Iterable[str]) -> None:
    """Raise unless a torch registry has the catalogue's names, in its order."""
    if list(registry) != list(names):
        raise RuntimeError(f"the {kind} registry has {list(registry)}, the catalogue {list(names)}")
