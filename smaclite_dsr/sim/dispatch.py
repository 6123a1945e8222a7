"""Calling a numba kernel on the hot path without numba's per-call type dispatch.

numba's dispatcher types every argument of every call, and for a NamedTuple it also writes the class's
and every field's name into the fingerprint it types it by: a call with a `BattleState` (18 arrays)
cost about twice the dispatch of the same arrays as positional arguments, and a combat step makes
about ten such calls (measured, through the dispatcher: one 5m_vs_6m env at 1.8k steps/s instead of
2.8-3.9k). A world's and an env's structs keep their field types for life, and the other arguments are
arrays the caller allocates with fixed dtypes, so the dispatch is done once, on the first call, and
the kernel's machine code is called directly after that (it still unboxes every array it is given).
"""
from __future__ import annotations

from typing import Any

import numba


class FixedTypes:
    """`kernel` for a caller whose argument types never change: the first call compiles the kernel for
    them (or loads it from numba's on-disk cache, as a plain call does) and keeps its machine code;
    later calls go straight to it. The machine code does not check types, so every later call must pass
    the same types: the same structs, and arrays of the same dtype, dimensions and C order."""

    __slots__ = ("kernel", "_call")

    def __init__(self, kernel: Any):
        self.kernel = kernel
        self._call = None

    def __call__(self, *args: Any) -> Any:
        if self._call is None:
            self._call = self.kernel.compile(tuple(numba.typeof(a) for a in args))
        return self._call(*args)
