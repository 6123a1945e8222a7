"""Movement and collisions in pymunk, for all envs of a batch in one `Space`.

Each env's playable area is a walled box, and the boxes sit side by side in one space, far enough
apart never to touch, so one `space.step` moves every unit of every env and one batched read or write
(`pymunk.batch`) moves all their data. Units are dynamic circle bodies with infinite moment (no spin),
no elasticity and no friction; ground units collide with ground units, air units with air units, and
both with the walls. A dead unit keeps its body but its shape filter collides with nothing; bodies are
never removed mid-episode (removal reorders the batch records).
"""
from __future__ import annotations

import numpy as np
import pymunk
import pymunk.batch as pb

GROUND, AIR, WALL = 0b001, 0b010, 0b100
_FILTERS = {
    "ground": pymunk.ShapeFilter(categories=GROUND, mask=GROUND | WALL),
    "air": pymunk.ShapeFilter(categories=AIR, mask=AIR | WALL),
    "dead": pymunk.ShapeFilter(categories=0, mask=0),
}
ENV_GAP = 16.0
"""Distance between neighbouring envs' boxes in the shared space."""
COLLISION_SLOP = 0.01
"""Allowed overlap, world units: pymunk's default 0.1 is 13% of two marines' radii."""
SOLVER_ITERATIONS = 5


class PhysicsWorld:
    """The pymunk side of a batch of envs: positions in, velocities out, (n_envs, n_units) at a time."""

    def __init__(self, n_envs: int, n_units: int, playable: tuple[float, float, float, float]):
        self.n_envs, self.n_units = n_envs, n_units
        x0, y0, x1, y1 = playable
        self.space = pymunk.Space()
        self.space.collision_slop = COLLISION_SLOP
        self.space.iterations = SOLVER_ITERATIONS
        # env e's local coordinates are shifted by offset[e] in the shared space
        stride = (x1 - x0) + ENV_GAP
        self.offset = np.zeros((n_envs, 1, 2))
        self.offset[:, 0, 0] = np.arange(n_envs) * stride
        walls = []
        for e in range(n_envs):
            ox = float(self.offset[e, 0, 0])
            corners = [(x0 + ox, y0), (x1 + ox, y0), (x1 + ox, y1), (x0 + ox, y1)]
            for a, b in zip(corners, corners[1:] + corners[:1]):
                seg = pymunk.Segment(self.space.static_body, a, b, 0.0)
                seg.filter = pymunk.ShapeFilter(categories=WALL, mask=GROUND | AIR)
                seg.elasticity = seg.friction = 0.0
                walls.append(seg)
        self.space.add(*walls)
        self.bodies: list[pymunk.Body] = []
        self.shapes: list[pymunk.Circle] = []
        for _ in range(n_envs * n_units):
            body = pymunk.Body(1.0, float("inf"))
            shape = pymunk.Circle(body, 0.5)
            shape.elasticity = shape.friction = 0.0
            shape.filter = _FILTERS["dead"]
            self.space.add(body, shape)
            self.bodies.append(body)
            self.shapes.append(shape)
        # batch records cover the dynamic bodies first, in insertion order, then the static body
        self._read = pb.Buffer()
        pb.get_space_bodies(self.space, pb.BodyFields.POSITION, self._read)
        self.n_records = len(np.frombuffer(self._read.float_buf(), np.float64)) // 2
        self._vel = np.zeros((self.n_records, 2))
        self._pos = np.zeros((self.n_records, 2))
        self._vel_buf = pb.Buffer()
        self._vel_buf.set_float_buf(self._vel.reshape(-1))
        self._pos_buf = pb.Buffer()
        self._pos_buf.set_float_buf(self._pos.reshape(-1))
        self._n = n_envs * n_units

    def place(self, env_ids: np.ndarray, pos: np.ndarray, radius: np.ndarray, air: np.ndarray,
              alive: np.ndarray, all_pos: np.ndarray) -> None:
        """Start episodes: put the units of `env_ids` at `pos` (local coordinates), at rest.

        `all_pos` is the (n_envs, n_units, 2) array of every env's current positions, which the batch
        write needs in full."""
        for k, e in enumerate(env_ids):
            for u in range(self.n_units):
                i = e * self.n_units + u
                shape = self.shapes[i]
                if shape.radius != radius[k, u]:
                    shape.unsafe_set_radius(float(radius[k, u]))
                    self.bodies[i].mass = float(radius[k, u]) ** 2 * 4.0
                shape.filter = _FILTERS["dead" if not alive[k, u] else ("air" if air[k, u] else "ground")]
        world = all_pos + self.offset
        self._pos[: self._n] = world.reshape(-1, 2)
        self._vel[:] = 0.0
        pb.set_space_bodies(self.space, pb.BodyFields.POSITION, self._pos_buf)
        pb.set_space_bodies(self.space, pb.BodyFields.VELOCITY, self._vel_buf)
        self.space.reindex_shapes_for_body(self.space.static_body)

    def kill(self, env: int, unit: int) -> None:
        self.shapes[env * self.n_units + unit].filter = _FILTERS["dead"]

    def step(self, vel: np.ndarray, dt: float, out_pos: np.ndarray, out_vel: np.ndarray) -> None:
        """Set every unit's velocity (n_envs, n_units, 2), advance dt, read positions and velocities."""
        self._vel[: self._n] = vel.reshape(-1, 2)
        pb.set_space_bodies(self.space, pb.BodyFields.VELOCITY, self._vel_buf)
        self.space.step(dt)
        self._read.clear()
        pb.get_space_bodies(self.space, pb.BodyFields.POSITION | pb.BodyFields.VELOCITY, self._read)
        rec = np.frombuffer(self._read.float_buf(), np.float64).reshape(-1, 4)[: self._n]
        out_pos[:] = rec[:, 0:2].reshape(self.n_envs, self.n_units, 2) - self.offset
        out_vel[:] = rec[:, 2:4].reshape(self.n_envs, self.n_units, 2)
