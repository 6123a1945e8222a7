"""Which unit type can attack which, as the combat kernels ask it (kept out of `unit_types`, which the
scenario loader reads, so that loading a scenario does not import numba)."""
from smaclite_dsr.sim.kernel import kernel
from smaclite_dsr.sim.unit_types import C_AIR, C_DAMAGE, C_HEAL, C_HITS_AIR, C_HITS_GROUND


@kernel(inline="always")
def can_hit(stats, attacker_type, target_type):
    """Whether a unit type can attack another: healers never attack; air targets need anti-air."""
    if stats[attacker_type, C_HEAL] > 0 or stats[attacker_type, C_DAMAGE] <= 0:
        return False
    if stats[target_type, C_AIR] > 0:
        return stats[attacker_type, C_HITS_AIR] > 0
    return stats[attacker_type, C_HITS_GROUND] > 0
