"""Movement and collisions in pymunk, for all envs of a batch in one `Space`.

Each env's playable area is a box, and up to `ENVS_PER_SPACE` boxes sit side by side in one space,
far enough apart never to touch, so one `space.step` moves every unit of those envs and one batched
read or write (`pymunk.batch`) moves all their data. (One space for every env of a large batch is
slower: chipmunk's broad phase over hundreds of moving bodies costs more than a few more calls.)
Units are dynamic circle bodies with infinite moment (no spin), no elasticity and no friction;
ground units collide with ground units and air units with air units. The box's walls are a pathing
limit applied to the velocities (`combat._keep_inside`). A dead unit keeps its body but its shape
filter collides with nothing; bodies are never removed mid-episode (removal reorders the batch
records).
"""
from __future__ import annotations

import numpy as np
import pymunk
import pymunk.batch as pb
from pymunk._chipmunk import ffi, lib

from smaclite_dsr.sim.kernel import kernel

GROUND, AIR = 0b01, 0b10
_DEAD, _GROUND, _AIR = 0, 1, 2
_LAYER_FILTERS = (
    pymunk.ShapeFilter(categories=0, mask=0),
    pymunk.ShapeFilter(categories=GROUND, mask=GROUND),
    pymunk.ShapeFilter(categories=AIR, mask=AIR),
)
ENV_GAP = 16.0
"""Distance between neighbouring envs' boxes in the shared space."""
COLLISION_SLOP = 0.01
"""Allowed overlap, world units: pymunk's default 0.1 is 13% of two marines' radii."""
SOLVER_ITERATIONS = 5
ENVS_PER_SPACE = 8


class _Space:
    """One pymunk space holding envs [lo, hi) of the batch, with preallocated batch records."""

    def __init__(self, lo: int, hi: int, n_units: int, stride: float):
        self.lo, self.hi = lo, hi
        n_envs = hi - lo
        self.space = pymunk.Space()
        self.space.collision_slop = COLLISION_SLOP
        self.space.iterations = SOLVER_ITERATIONS
        # env lo + k's local coordinates are shifted by offset[k] in this space
        self.offset = np.zeros((n_envs, 1, 2))
        self.offset[:, 0, 0] = np.arange(n_envs) * stride
        self.bodies: list[pymunk.Body] = []
        self.shapes: list[pymunk.Circle] = []
        for _ in range(n_envs * n_units):
            body = pymunk.Body(1.0, float("inf"))
            shape = pymunk.Circle(body, 0.5)
            shape.elasticity = shape.friction = 0.0
            shape.filter = _LAYER_FILTERS[_DEAD]
            self.space.add(body, shape)
            self.bodies.append(body)
            self.shapes.append(shape)
        # Batch records cover the dynamic bodies first, in insertion order, then the static body. The
        # hot path calls the batch iterators of `pymunk.batch` directly on preallocated numpy records
        # (what `pb.get_space_bodies` / `pb.set_space_bodies` do, minus ~10 us of Python per call).
        probe = pb.Buffer()
        pb.get_space_bodies(self.space, pb.BodyFields.POSITION, probe)
        n_records = len(np.frombuffer(probe.float_buf(), np.float64)) // 2
        n = n_envs * n_units
        self._vel = np.zeros((n_records, 2))
        # position, velocity; spare rows so the appending reader never reallocates the numpy memory
        self._rec = np.zeros((n_records + 4, 4))
        self._vel_buf, self._rec_buf = pb.Buffer(), pb.Buffer()
        self._vel_buf.set_float_buf(self._vel.reshape(-1))
        self._rec_buf.set_float_buf(self._rec.reshape(-1))
        self._set_vel = _batch(pb.BodyFields.VELOCITY, self._vel_buf)
        self._get_rec = _batch(pb.BodyFields.POSITION | pb.BodyFields.VELOCITY, self._rec_buf)
        self._set_rec = _batch(pb.BodyFields.POSITION | pb.BodyFields.VELOCITY, self._rec_buf)
        self.vel_view = self._vel[:n].reshape(n_envs, n_units, 2)
        self.rec_pos = self._rec[:n, 0:2].reshape(n_envs, n_units, 2)
        self.rec_vel = self._rec[:n, 2:4].reshape(n_envs, n_units, 2)
        self.checked = False

    def write(self, pos: np.ndarray, vel: np.ndarray) -> None:
        np.add(pos, self.offset, out=self.rec_pos)
        self.rec_vel[:] = vel
        self._set_rec.floatArray.num = 0
        lib.cpSpaceEachBody(self.space._space, _SET_FN, self._set_rec)

    def step(self, vel: np.ndarray, dt: float, out_pos: np.ndarray, out_vel: np.ndarray) -> None:
        _copy_in(vel, self.vel_view)
        self._set_vel.floatArray.num = 0
        lib.cpSpaceEachBody(self.space._space, _SET_FN, self._set_vel)
        if self.checked:
            lib.cpSpaceStep(self.space._space, dt)  # = space.step: nothing is added, removed or called back
        else:
            self.space.step(dt)  # the public step checks the masses set by `place` once
            self.checked = True
        self._get_rec.floatArray.num = 0
        lib.cpSpaceEachBody(self.space._space, _GET_FN, self._get_rec)
        _copy_out(self.rec_pos, self.rec_vel, self.offset, out_pos, out_vel)


@kernel
def _copy_in(vel, dst):
    """Velocities into the batch records (one call instead of numpy's per-op overhead)."""
    for e in range(vel.shape[0]):
        for u in range(vel.shape[1]):
            dst[e, u, 0] = vel[e, u, 0]
            dst[e, u, 1] = vel[e, u, 1]


@kernel
def _copy_out(rec_pos, rec_vel, offset, out_pos, out_vel):
    """Positions (back to local coordinates) and velocities out of the batch records."""
    for e in range(rec_pos.shape[0]):
        ox, oy = offset[e, 0, 0], offset[e, 0, 1]
        for u in range(rec_pos.shape[1]):
            out_pos[e, u, 0] = rec_pos[e, u, 0] - ox
            out_pos[e, u, 1] = rec_pos[e, u, 1] - oy
            out_vel[e, u, 0] = rec_vel[e, u, 0]
            out_vel[e, u, 1] = rec_vel[e, u, 1]


def _batch(fields: pb.BodyFields, buf: pb.Buffer):
    data = ffi.new("pmBatchedData *")
    data.fields = fields.value
    data.floatArray = buf._float_arr
    data.intArray = buf._int_arr
    return data


def _clear_bias(body: pymunk.Body) -> None:
    """Drop the body's pending position correction, so that a dead unit is inert. Chipmunk moves a
    body at the start of a step by its velocity plus the contact "bias" velocity of the previous
    solve, so a unit that has just died, or a padding slot whose body was a live unit last episode,
    would be pushed once by contacts it no longer has (pymunk hides the field: a position update
    over dt = 0 applies nothing and clears it). Live units keep chipmunk's behaviour as it is."""
    lib.cpBodyUpdatePosition(body._body, 0.0)


_SET_FN = ffi.addressof(lib, "pmSpaceBodySetIteratorFuncBatched")
_GET_FN = ffi.addressof(lib, "pmSpaceBodyGetIteratorFuncBatched")


class PhysicsWorld:
    """The pymunk side of a batch of envs: positions in, velocities out, (n_envs, n_units) at a time."""

    def __init__(self, n_envs: int, n_units: int, playable: tuple[float, float, float, float]):
        self.n_envs, self.n_units = n_envs, n_units
        x0, _, x1, _ = playable
        stride = (x1 - x0) + ENV_GAP
        self.spaces = [_Space(lo, min(lo + ENVS_PER_SPACE, n_envs), n_units, stride)
                       for lo in range(0, n_envs, ENVS_PER_SPACE)]
        self.shapes = [shape for sp in self.spaces for shape in sp.shapes]
        self.bodies = [body for sp in self.spaces for body in sp.bodies]
        self._radius = np.full((n_envs, n_units), 0.5)
        self._layer = np.full((n_envs, n_units), _DEAD)

    def place(self, env_ids: np.ndarray, radius: np.ndarray, air: np.ndarray, alive: np.ndarray,
              all_pos: np.ndarray, all_vel: np.ndarray) -> None:
        """Start episodes in `env_ids`: give their units these radii, layers and liveness, then write
        the positions and velocities (n_envs, n_units, 2; local coordinates) of every env that shares
        a space with them (the batch write covers a whole space)."""
        layer = np.where(alive, np.where(air, _AIR, _GROUND), _DEAD)
        touched = set()
        for k, e in enumerate(env_ids):
            base = e * self.n_units
            sp = self.spaces[e // ENVS_PER_SPACE]
            touched.add(e // ENVS_PER_SPACE)
            for u in np.flatnonzero(~alive[k]):  # slots dead from the start (padding) stay where placed
                _clear_bias(self.bodies[base + u])
            for u in np.flatnonzero(self._radius[e] != radius[k]):
                self.shapes[base + u].unsafe_set_radius(float(radius[k, u]))
                self.bodies[base + u].mass = float(radius[k, u]) ** 2 * 4.0
                self._radius[e, u] = radius[k, u]
                sp.checked = False
            for u in np.flatnonzero(self._layer[e] != layer[k]):
                self.shapes[base + u].filter = _LAYER_FILTERS[layer[k, u]]
                self._layer[e, u] = layer[k, u]
        for c in sorted(touched):
            sp = self.spaces[c]
            sp.write(all_pos[sp.lo:sp.hi], all_vel[sp.lo:sp.hi])

    def kill(self, env: int, unit: int) -> None:
        self.shapes[env * self.n_units + unit].filter = _LAYER_FILTERS[_DEAD]
        _clear_bias(self.bodies[env * self.n_units + unit])
        self._layer[env, unit] = _DEAD

    def step(self, vel: np.ndarray, dt: float, out_pos: np.ndarray, out_vel: np.ndarray) -> None:
        """Set every unit's velocity (n_envs, n_units, 2), advance dt, read positions and velocities."""
        for sp in self.spaces:
            sp.step(vel[sp.lo:sp.hi], dt, out_pos[sp.lo:sp.hi], out_vel[sp.lo:sp.hi])
