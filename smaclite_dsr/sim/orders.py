"""Unit orders, as SMAC gives them: stop, move to a point, attack a unit, heal a unit; plus the
scripted side's attack-move. Stored as small ints in an (envs, units) array."""
from enum import IntEnum

STOP, MOVE, ATTACK, HEAL, ATTACK_MOVE = 0, 1, 2, 3, 4


class Order(IntEnum):
    STOP = STOP
    MOVE = MOVE
    """Walk to `goal`, then stop."""
    ATTACK = ATTACK
    """Walk into range of `target` (edge to edge), then fire on cooldown; stop when it dies."""
    HEAL = HEAL
    """Walk into range of `target`, then heal it with energy."""
    ATTACK_MOVE = ATTACK_MOVE
    """Walk to `goal`, engaging opponents on the way (scripted side only)."""
