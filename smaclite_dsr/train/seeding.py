"""The seeds a run derives from its own: one stream id per use, so that each use's randomness is fixed by
the run seed alone and no use shifts another's (`train.loop`'s "Randomness")."""
from __future__ import annotations

import numpy as np

SEGMENT, TEST, EXPLORE, SIGHT, TEST_GEN, COLLECT = 1, 2, 3, 4, 5, 6
"""Stream ids of the seeds derived from the run seed."""


def derive_seed(seed: int, stream: int, index: int = 0) -> int:
    return int(np.random.SeedSequence([seed, stream, index]).generate_state(1)[0])
