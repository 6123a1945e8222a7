"""The one time base of the simulator.

SMAC advances the game 8 game loops per env step (`step_mul=8`); SC2 runs 22.4 loops per second at
"Faster" speed, the speed at which liquipedia (and SMAClite's JSON) quote unit speeds and cooldowns.
So one tick here is one game loop of 1/22.4 Faster-seconds, and the unit table holds Faster values.
Rules that SC2 states in Normal-speed seconds (16 loops each) are converted to loops below.

SMAClite and SMAX instead tick 1/16 s with Faster stats, which runs the game 1.4x faster per step than
SMAC; we keep SMAC's 8 loops per step.
"""

LOOPS_PER_SECOND = 22.4
"""Game loops per Faster-speed second."""
LOOP_SECONDS = 1.0 / LOOPS_PER_SECOND
"""Length of one tick, in Faster-speed seconds: the physics time step."""
LOOPS_PER_STEP = 8
"""Game loops per env step (SMAC's step_mul)."""
PHYSICS_LOOPS = 2
"""pymunk integrates movement over 2 game loops at a time (dt = 2/22.4 s, 0.14 units of marine travel
per loop); the combat rules still run every loop. Halves the physics cost, the largest of a step."""
LOOPS_PER_NORMAL_SECOND = 16.0

SHIELD_REGEN_PER_LOOP = 2.0 / LOOPS_PER_NORMAL_SECOND
"""Shields regenerate 2 per Normal second (2.8 per Faster second)..."""
SHIELD_REGEN_DELAY_LOOPS = 10 * 16
"""... once 10 Normal seconds (160 loops, 7.14 Faster seconds) have passed without damage."""
ENERGY_REGEN_PER_LOOP = 0.5625 / LOOPS_PER_NORMAL_SECOND
"""Energy regenerates 0.5625 per Normal second (0.7875 per Faster second)."""
HEAL_ENERGY_PER_HP = 1.0 / 3.0
"""A medivac spends 1 energy per 3 hp healed."""
HEAL_START_ENERGY = 5.0
"""A medivac needs 5 energy to start healing a new target."""


def seconds_to_loops(seconds: float) -> int:
    """Weapon cooldowns in whole game loops: SC2 resolves attacks on loop boundaries."""
    return max(1, int(round(seconds * LOOPS_PER_SECOND)))
