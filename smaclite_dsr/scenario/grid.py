"""Grid-world scenarios: Level-Based Foraging (`kind: lbf`) and the Multi-Robot Warehouse (`kind: rware`).

Each file names one task of the reference packages (`lbforaging` 2.0, `rware` 2.0) by its parameters,
with the package's own names, so the env can build the package's env from them unchanged:

    name: lbf-10x10-4p-2f-coop
    kind: lbf
    description: ...
    field_size: 10            # or [rows, cols]
    players: 4
    max_num_food: 2
    force_coop: true
    min_player_level: 1       # optional, the package's registered values
    max_player_level: 2
    min_food_level: 1
    max_food_level: null      # null: the sum of the three lowest player levels
    penalty: 0.0
    avail_actions: valid      # valid: the package's valid-action mask; all: every action available
    episode_limit: 50         # lbforaging's max_episode_steps
    sight_range: 10           # default d, in grid cells (the field size sees the whole field)
    return_scale: 1.0         # DSR divides episode returns by this (appendix B)

    name: rware-tiny-2ag
    kind: rware
    shelf_columns: 3          # odd
    shelf_rows: 1
    column_height: 8
    n_agents: 2
    request_queue_size: 2     # optional, default n_agents (the package's normal difficulty)
    max_inactivity_steps: null
    reward_type: individual   # individual | global | two_stage
    episode_limit: 500        # rware's max_steps
    sight_range: 5            # default d (and default max_sight_range, the range the env is built at)
    return_scale: 1.0
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from smaclite_dsr.scenario.combat_map import MIN_RETURN_SCALE
from smaclite_dsr.validate import Fields

MAX_SIDE = 128
"""Largest grid side (LBF field, RWARE warehouse), in cells: far beyond the papers' tasks (at most 20)."""
MAX_AGENTS = 64
"""Most agents of a grid task."""
MAX_EPISODE_LIMIT = 100_000
MAX_LEVEL = 1000
MAX_LBF_PAIRS = 2048
"""Most players x (players + max_num_food) of an LBF task: lbforaging builds each player's observation
by looping over the players and the food in Python, about 6 us a pair of players here, so this keeps a
step under about 15 ms (the package's registered tasks have at most 9 players and 9 food: 162)."""
MAX_RWARE_CELLS = 4096
"""Most n_agents x (2R+1)^2 of an RWARE task at sensor range R: rware builds each robot's window cell by
cell in Python, about 5 us a cell here, so this keeps a step under about 25 ms (the package registers
up to 19 robots, which this admits up to R = 6; the paper's tasks have 2 robots at R = 5: 242)."""


def check_rware_cells(n_agents: int, sensor_range: int) -> str | None:
    """Why n_agents robots at sensor range R are too many window cells to build per step, or None."""
    cells = n_agents * (2 * sensor_range + 1) ** 2
    if cells <= MAX_RWARE_CELLS:
        return None
    widest = int(((MAX_RWARE_CELLS / n_agents) ** 0.5 - 1) // 2)
    return (f"at most {MAX_RWARE_CELLS:,} observation cells a step (n_agents x (2R+1)^2, here {n_agents} x "
            f"{(2 * sensor_range + 1) ** 2} = {cells:,}): with {n_agents} robots, a range of at most {widest}")


def _sight(f: Fields, default: int, rows: int, cols: int) -> int:
    """A sight range in whole grid cells (a number like 6 or 6.0), at most the grid's largest side:
    from any cell, that range already sees the whole grid (a larger one is refused, not clamped, as
    it would see nothing more)."""
    value = f.float("sight_range", default, positive=True, max=MAX_SIDE)
    f.check(value == int(value), "sight_range", "a whole number of grid cells", f.raw("sight_range", default))
    f.check(value <= max(rows, cols), "sight_range", f"at most {max(rows, cols)} (the largest side of the "
            f"{rows}x{cols} grid; that range already sees the whole grid)", f.raw("sight_range", default))
    return int(value)


def max_food(rows: int, cols: int) -> int:
    """The most food lbforaging can place on a rows x cols field: it keeps food off the border and
    never puts two food side by side or diagonally adjacent, so at most one per 2x2 block of the
    interior."""
    return -(-(rows - 2) // 2) * -(-(cols - 2) // 2)


@dataclass(frozen=True)
class LBFScenario:
    """A Level-Based Foraging task: the keyword arguments of `lbforaging.foraging.ForagingEnv`."""

    name: str
    source: str
    episode_limit: int
    field_size: tuple[int, int]
    players: int
    max_num_food: int
    force_coop: bool
    min_player_level: int = 1
    max_player_level: int = 2
    min_food_level: int = 1
    max_food_level: int | None = None
    penalty: float = 0.0
    sight_range: float = 10.0
    """Default sight range d in grid cells (the package's `sight`)."""
    return_scale: float = 1.0
    description: str = ""
    avail_actions: str = "valid"
    """`valid`: the avail mask is the package's valid actions; `all`: every action is reported available,
    as EPyMARL's gym wrapper (the paper's framework) reports them, and the package turns an invalid
    one into NONE. The condition decides learning at small budgets (docs/environments.md, "LBF's action
    condition")."""
    kind: str = "lbf"

    @property
    def n_agents(self) -> int:
        return self.players

    def package_kwargs(self, sight: int) -> dict[str, Any]:
        """`ForagingEnv(**kwargs)` for this task (the package's registered defaults for the rest)."""
        return dict(players=self.players, min_player_level=self.min_player_level,
                    max_player_level=self.max_player_level, min_food_level=self.min_food_level,
                    max_food_level=self.max_food_level, field_size=self.field_size,
                    max_num_food=self.max_num_food, sight=int(sight), max_episode_steps=self.episode_limit,
                    force_coop=self.force_coop, normalize_reward=True, grid_observation=False,
                    observe_agent_levels=True, penalty=self.penalty)


LBF_AVAIL_ACTIONS = ("valid", "all")


def parse_lbf(data: dict, source: str) -> LBFScenario:
    f = Fields(data, source)
    f.str("kind", "lbf", choices=("lbf",))
    name = f.str("name")
    episode_limit = f.int("episode_limit", 50, min=1, max=MAX_EPISODE_LIMIT)
    raw_size = f.raw("field_size")
    if isinstance(raw_size, int) and not isinstance(raw_size, bool):
        size = (raw_size, raw_size)
    elif (isinstance(raw_size, list) and len(raw_size) == 2
          and all(isinstance(v, int) and not isinstance(v, bool) for v in raw_size)):
        size = (raw_size[0], raw_size[1])
    else:
        f.fail("field_size", "an integer or a list [rows, cols] of integers", raw_size)
    # lbforaging places food in rows and columns 1..side-2, away from the border.
    f.check(3 <= min(size) and max(size) <= MAX_SIDE, "field_size", f"sides of 3 to {MAX_SIDE} cells", raw_size)
    rows, cols = size
    players = f.int("players", min=1, max=MAX_AGENTS)
    f.check(players < rows * cols // 2, "players", f"at most {rows * cols // 2 - 1} players on a {rows}x{cols} "
            "field (players and food take at most half of its cells)", players)
    max_num_food = f.int("max_num_food", min=1)
    f.check(max_num_food <= max_food(rows, cols), "max_num_food", f"at most {max_food(rows, cols)} food on a "
            f"{rows}x{cols} field (lbforaging keeps food off the border and apart: one per 2x2 block of the "
            "interior)", max_num_food)
    f.check(players + max_num_food <= rows * cols // 2, "max_num_food", f"at most {rows * cols // 2 - players} "
            f"food with {players} players (players and food take at most half of the {rows * cols} cells)",
            max_num_food)
    pairs = players * (players + max_num_food)
    blame = "players" if players * (players + 1) > MAX_LBF_PAIRS else "max_num_food"  # what has to give
    f.check(pairs <= MAX_LBF_PAIRS, blame, f"players x (players + max_num_food) at most {MAX_LBF_PAIRS:,} (here "
            f"{players} x {players + max_num_food} = {pairs:,}; lbforaging builds every player's observation over "
            "all players and food in Python)", players if blame == "players" else max_num_food)
    force_coop = f.bool("force_coop", False)
    min_pl = f.int("min_player_level", 1, min=1, max=MAX_LEVEL)
    max_pl = f.int("max_player_level", 2, min=1, max=MAX_LEVEL)
    f.check(min_pl <= max_pl, "max_player_level", f"an integer >= min_player_level ({min_pl})", max_pl)
    min_fl = f.int("min_food_level", 1, min=1, max=MAX_LEVEL)
    max_fl = f.raw("max_food_level", None)
    if max_fl is not None:
        max_fl = f.int("max_food_level", min=min_fl, max=MAX_LEVEL)
    elif not force_coop:  # lbforaging draws food levels up to the sum of the three lowest player levels
        lowest = min(3, players) * min_pl
        f.check(min_fl <= lowest, "min_food_level", f"at most {lowest} with max_food_level null (food levels are "
                f"drawn up to the sum of the {min(3, players)} lowest player levels, which can be {lowest})", min_fl)
    scenario = LBFScenario(
        name=name, source=source, episode_limit=episode_limit, field_size=size, players=players,
        max_num_food=max_num_food, force_coop=force_coop, min_player_level=min_pl, max_player_level=max_pl,
        min_food_level=min_fl, max_food_level=max_fl, penalty=f.float("penalty", 0.0, min=0.0, max=1e6),
        sight_range=float(_sight(f, max(size), rows, cols)),
        return_scale=f.float("return_scale", 1.0, min=MIN_RETURN_SCALE, max=1e9), description=f.str("description", ""),
        avail_actions=f.str("avail_actions", "valid", choices=LBF_AVAIL_ACTIONS),
    )
    f.done()
    return scenario


RWARE_REWARD_TYPES = ("individual", "global", "two_stage")


def _rware_sight(f: Fields, rows: int, cols: int, n_agents: int) -> int:
    """The sight range, also the sensor range the env is built at by default (see MAX_RWARE_CELLS)."""
    d = _sight(f, 1, rows, cols)
    too_many = check_rware_cells(n_agents, d)
    f.check(too_many is None, "sight_range", too_many or "", d)
    return d


@dataclass(frozen=True)
class RWAREScenario:
    """A Multi-Robot Warehouse task: the keyword arguments of `rware.warehouse.Warehouse` (flattened
    observations, no message bits) except the sensor range, which the env sets."""

    name: str
    source: str
    episode_limit: int
    shelf_columns: int
    shelf_rows: int
    column_height: int
    n_agents: int
    request_queue_size: int
    max_inactivity_steps: int | None = None
    reward_type: str = "individual"
    sight_range: float = 5.0
    """Default sight range d in grid cells; also the default range the env is built at."""
    return_scale: float = 1.0
    description: str = ""
    kind: str = "rware"

    @property
    def grid_size(self) -> tuple[int, int]:
        """(rows, cols) of the warehouse, as rware lays it out."""
        return (self.column_height + 1) * self.shelf_rows + 2, 3 * self.shelf_columns + 1

    def package_kwargs(self, sensor_range: int) -> dict[str, Any]:
        from rware.warehouse import ObservationType, RewardType

        return dict(shelf_columns=self.shelf_columns, column_height=self.column_height,
                    shelf_rows=self.shelf_rows, n_agents=self.n_agents, msg_bits=0,
                    sensor_range=int(sensor_range), request_queue_size=self.request_queue_size,
                    max_inactivity_steps=self.max_inactivity_steps, max_steps=self.episode_limit,
                    reward_type=RewardType[self.reward_type.upper()],
                    observation_type=ObservationType.FLATTENED)


def parse_rware(data: dict, source: str) -> RWAREScenario:
    f = Fields(data, source)
    f.str("kind", "rware", choices=("rware",))
    name = f.str("name")
    episode_limit = f.int("episode_limit", 500, min=1, max=MAX_EPISODE_LIMIT)
    shelf_columns = f.int("shelf_columns", min=1, max=(MAX_SIDE - 1) // 3)
    f.check(shelf_columns % 2 == 1, "shelf_columns", "an odd number (rware supports only odd counts)",
            shelf_columns)
    shelf_rows = f.int("shelf_rows", min=1, max=MAX_SIDE // 2)
    column_height = f.int("column_height", min=1, max=MAX_SIDE)
    f.check((column_height + 1) * shelf_rows + 2 <= MAX_SIDE, "column_height",
            f"a warehouse of at most {MAX_SIDE} rows ((column_height + 1) * shelf_rows + 2)", column_height)
    rows, cols = (column_height + 1) * shelf_rows + 2, 3 * shelf_columns + 1
    n_agents = f.int("n_agents", min=1)
    f.check(n_agents <= rows * cols, "n_agents", f"at most {rows * cols} agents (cells of the "
            f"{rows}x{cols} warehouse)", n_agents)
    f.check(n_agents <= MAX_AGENTS, "n_agents", f"at most {MAX_AGENTS} agents", n_agents)
    # Two cells per shelf column and row; the middle column of the bottom row is the goal queue.
    n_shelves = 2 * shelf_columns * column_height * shelf_rows - 2 * column_height
    f.check(n_shelves > 0, "shelf_columns", "a layout with shelves (one shelf column and row leave none "
            "beside the goal queue)", shelf_columns)
    queue = f.int("request_queue_size", n_agents, min=1)
    f.check(queue <= n_shelves, "request_queue_size", f"at most {n_shelves} (the number of shelves)", queue)
    inactivity = f.raw("max_inactivity_steps", None)
    if inactivity is not None:
        inactivity = f.int("max_inactivity_steps", min=1, max=MAX_EPISODE_LIMIT)
    scenario = RWAREScenario(
        name=name, source=source, episode_limit=episode_limit, shelf_columns=shelf_columns,
        shelf_rows=shelf_rows, column_height=column_height, n_agents=n_agents, request_queue_size=queue,
        max_inactivity_steps=inactivity, reward_type=f.str("reward_type", "individual", choices=RWARE_REWARD_TYPES),
        sight_range=float(_rware_sight(f, rows, cols, n_agents)),
        return_scale=f.float("return_scale", 1.0, min=MIN_RETURN_SCALE, max=1e9),
        description=f.str("description", ""),
    )
    f.done()
    return scenario
