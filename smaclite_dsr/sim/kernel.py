"""`kernel`: numba's `njit(cache=True)` for this package, with a cache that any edit of a kernel source
invalidates.

numba checks a cached function against its own file only: a change "in symbols defined in another
file" is a documented limit of its cache. A kernel that inlines a helper from another module keeps the
helper's old machine code after the helper is edited (`game_loop.tick` went on running the old
`enemy_ai.choose_orders` after it was changed, with no recompilation and no warning). So every kernel
is stamped instead with one digest of the sources it can reach: the modules of its own package and the
simulator's (layers import downwards, so `envs/combat`'s kernels reach `sim`'s and never the reverse).
An edit anywhere there recompiles them all once (10-20 s of one core on an idle machine); an unchanged tree loads.
"""
from __future__ import annotations

import hashlib
import os
from typing import Any

from numba import njit
from numba.core import caching

SIM_DIR = os.path.dirname(os.path.abspath(__file__))
PACKAGE_DIR = os.path.dirname(SIM_DIR)

_digests: dict[str, str] = {}


def sources_digest(directory: str) -> str:
    """The digest of every module in `directory` and in the simulator's (name and bytes, sorted)."""
    directory = os.path.abspath(directory)
    if directory not in _digests:
        h = hashlib.sha256()
        for d in sorted({directory, SIM_DIR}):
            for name in sorted(os.listdir(d)):
                if name.endswith(".py"):
                    h.update(os.path.relpath(os.path.join(d, name), PACKAGE_DIR).encode())
                    with open(os.path.join(d, name), "rb") as f:
                        h.update(hashlib.sha256(f.read()).digest())
        _digests[directory] = h.hexdigest()
    return _digests[directory]


def _is_ours(py_file: str) -> bool:
    return os.path.abspath(py_file).startswith(PACKAGE_DIR + os.sep)


class _TreeStamp:
    """A locator mixin: this package's kernels only, stamped with their sources' digest instead of their
    own file's time and size."""

    @classmethod
    def from_function(cls, py_func: Any, py_file: str) -> Any:
        if not _is_ours(py_file):
            return None
        return super().from_function(py_func, py_file)

    def get_source_stamp(self) -> str:
        return sources_digest(os.path.dirname(self._py_file))


def _locator(name: str) -> type | None:
    """numba's locator class `name` (public from numba 0.61, underscored before)."""
    return getattr(caching, name, None) or getattr(caching, "_" + name, None)


def _install() -> None:
    impl = _locator("CacheImpl")
    if impl is None or any(issubclass(c, _TreeStamp) for c in impl._locator_classes):
        return
    ours = [type(f"Tree{base.__name__.lstrip('_')}", (_TreeStamp, base), {})
            for base in filter(None, map(_locator, ("UserProvidedCacheLocator", "InTreeCacheLocator",
                                                    "UserWideCacheLocator")))]
    impl._locator_classes = ours + list(impl._locator_classes)


_install()


def kernel(fn: Any = None, **options: Any) -> Any:
    """`@kernel` or `@kernel(inline="always")`: `numba.njit(cache=True, **options)`, cached as above."""
    jit = njit(cache=True, **options)
    return jit if fn is None else jit(fn)
