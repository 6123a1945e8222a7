"""The entity view of a combat map (REFIL's entity scheme, used by CAMA and IM-Qatten).

Every unit slot is an entity (allies first, then enemies) with one feature row:
- a one-hot tag naming the slot: attack action 6+j targets the enemy tagged A+j, heal action 6+j
  the ally tagged j (on dynamic-team maps units take random slots each episode: REFIL's random tags);
- the unit's available-action bits except no-op and stop (ally entities only);
- the unit-type one-hot (when the scenario lists unit types);
- when alive: health, shield (when any unit type has shields), energy (healers) or weapon cooldown
  (allies only), position relative to the map centre and to the centre of mass of the live units,
  divided by the playable area's size. A dead unit keeps only its tag and type.
The observability mask (1 = hidden) of agent a over entity j is 1 when j is dead, absent, or at
distance >= its own d (`sight` is (E, A), one range per agent); an agent always sees itself. The sight
range changes only this mask. The entity mask (1 = absent) marks padded slots.
"""
from __future__ import annotations

from dataclasses import dataclass

from smaclite_dsr.sim.kernel import kernel
from smaclite_dsr.sim.unit_types import C_COOLDOWN_NORM, C_ENERGY, C_HEAL, C_HP, C_SHIELD


@dataclass(frozen=True)
class EntityLayout:
    n_agents: int
    n_enemies: int
    n_actions: int
    type_names: tuple[str, ...]
    shields: bool

    @property
    def n_entities(self) -> int:
        return self.n_agents + self.n_enemies

    def names(self) -> list[str]:
        return ([f"tag_{i}" for i in range(self.n_entities)]
                + [f"avail_{a}" for a in range(2, self.n_actions)]
                + [f"type_{t}" for t in self.type_names]
                + ["health"] + ["shield"] * self.shields
                + ["energy_or_cooldown", "map_x", "map_y", "com_x", "com_y"])

    @property
    def entity_dim(self) -> int:
        return len(self.names())


@kernel
def compute_entities(s, types, m, present, avail, out):
    """(E, n_entities, entity_dim) float32 entity features into `out`."""
    pos, alive, type_id, hp, shield, energy, cooldown = s.pos, s.alive, s.type_id, s.hp, s.shield, s.energy, s.cooldown
    stats = types.stats
    hp_max, shield_max, energy_max = stats[:, C_HP], stats[:, C_SHIELD], stats[:, C_ENERGY]
    cd_norm = stats[:, C_COOLDOWN_NORM]
    onehot, n_bits, shields, centre, extent = m.onehot, m.n_bits, m.shields, m.centre, m.extent
    n_agents, n_actions = m.n_agents, m.n_actions
    n_envs, n_ent = pos.shape[0], pos.shape[1]
    out[:] = 0.0
    avail_at = n_ent
    type_at = avail_at + n_actions - 2
    live_at = type_at + n_bits
    for e in range(n_envs):
        cx = cy = 0.0
        n_live = 0
        for u in range(n_ent):
            if alive[e, u]:
                cx += pos[e, u, 0]
                cy += pos[e, u, 1]
                n_live += 1
        if n_live:
            cx /= n_live
            cy /= n_live
        for u in range(n_ent):
            if not present[e, u]:
                continue
            t = type_id[e, u]
            out[e, u, u] = 1.0
            if u < n_agents:
                for k in range(2, n_actions):
                    out[e, u, avail_at + k - 2] = avail[e, u, k]
            if n_bits and onehot[t] >= 0:
                out[e, u, type_at + onehot[t]] = 1.0
            if not alive[e, u]:
                continue
            k = live_at
            out[e, u, k] = hp[e, u] / hp_max[t]
            k += 1
            if shields:
                out[e, u, k] = shield[e, u] / shield_max[t] if shield_max[t] > 0 else 0.0
                k += 1
            if u < n_agents:
                out[e, u, k] = energy[e, u] / energy_max[t] if stats[t, C_HEAL] > 0 else cooldown[e, u] / cd_norm[t]
            out[e, u, k + 1] = (pos[e, u, 0] - centre[0]) / extent[0]
            out[e, u, k + 2] = (pos[e, u, 1] - centre[1]) / extent[1]
            out[e, u, k + 3] = (pos[e, u, 0] - cx) / extent[0]
            out[e, u, k + 4] = (pos[e, u, 1] - cy) / extent[1]


@kernel
def compute_obs_mask(s, m, present, sight, out):
    """(E, n_agents, n_entities) int8, 1 = entity hidden from the agent under its sight range d."""
    pos, alive, n_agents = s.pos, s.alive, m.n_agents
    n_envs, n_ent = pos.shape[0], pos.shape[1]
    for e in range(n_envs):
        for a in range(n_agents):
            d2 = sight[e, a] * sight[e, a]
            for u in range(n_ent):
                if u == a and present[e, u]:
                    out[e, a, u] = 0
                    continue
                if not alive[e, u] or not alive[e, a]:
                    out[e, a, u] = 1
                    continue
                dx = pos[e, u, 0] - pos[e, a, 0]
                dy = pos[e, u, 1] - pos[e, a, 1]
                out[e, a, u] = 1 if dx * dx + dy * dy >= d2 else 0

