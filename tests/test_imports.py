"""The package's import graph, read from its source with `ast`: no cycle, layers import downwards only
(DESIGN.md's table), and no module imports one of the package's own modules inside a function."""
import ast
import graphlib
import subprocess
import sys
from pathlib import Path

import pytest

import smaclite_dsr

ROOT = Path(smaclite_dsr.__file__).parent
LAYERS = ("sim", "scenario", "envs", "sight", "adapters", "nets", "learners", "train", "experiments", "cli")
"""DESIGN.md's order: each layer imports only those before it (and its own modules); `adapters` (the env
that runs DSR itself and the BenchMARL tasks, whose envs can run DSR) joins `envs` and `sight`."""
TOP_LEVEL = {"smaclite_dsr.validate": -1, "smaclite_dsr.paths": -1, "smaclite_dsr.output_paths": -1,
             "smaclite_dsr.gymnasium_ids": LAYERS.index("sight")}
"""The package's own top-level modules: validate and paths below every layer; the gymnasium ids (they
name a sight range or DSR)."""
EXTRA_ADAPTERS = {"smaclite_dsr.envs.torchrl_env": {"torchrl", "tensordict"},
                  "smaclite_dsr.adapters.benchmarl_task": {"torchrl", "tensordict", "benchmarl"}}
"""The modules of the `torchrl` and `benchmarl` extras and the libraries they may import."""


def _modules() -> dict[str, ast.Module]:
    out = {}
    for path in ROOT.rglob("*.py"):
        parts = path.relative_to(ROOT.parent).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = ast.parse(path.read_text(), str(path))
    return out


MODULES = _modules()


def _imported(node: ast.AST) -> list[str]:
    """The package's modules an import statement names (`from a.b import c`: a.b.c when c is a module)."""
    if isinstance(node, ast.Import):
        return [a.name for a in node.names if a.name.split(".")[0] == "smaclite_dsr"]
    if isinstance(node, ast.ImportFrom) and node.level == 0 and (node.module or "").split(".")[0] == "smaclite_dsr":
        return [f"{node.module}.{a.name}" if f"{node.module}.{a.name}" in MODULES else node.module for a in node.names]
    return []


def _graph() -> dict[str, set[str]]:
    """module -> the modules importing it runs: those it names, and their packages' __init__ (but not
    its own packages', which run before it)."""
    graph = {}
    for name, tree in MODULES.items():
        own = {".".join(name.split(".")[:k]) for k in range(1, name.count(".") + 2)}
        deps = set()
        for node in ast.walk(tree):
            for target in _imported(node):
                parts = target.split(".")
                deps |= {target} | {".".join(parts[:k]) for k in range(1, len(parts))} - own
        graph[name] = deps
    return graph


def _rank(module: str) -> int:
    if module in TOP_LEVEL:
        return TOP_LEVEL[module]
    return LAYERS.index(module.split(".")[1])


def test_graph_reads_the_real_package():
    graph = _graph()
    assert {"smaclite_dsr.train.loop", "smaclite_dsr.cli.evaluate", "smaclite_dsr.sim.world"} <= set(graph)
    assert {"smaclite_dsr.train.policy", "smaclite_dsr.train.rollout", "smaclite_dsr.train"} <= \
        graph["smaclite_dsr.cli.evaluate"]
    assert "smaclite_dsr.train" not in graph["smaclite_dsr.train.loop"]  # its own package's __init__


def test_no_import_cycle():
    order = list(graphlib.TopologicalSorter(_graph()).static_order())  # raises CycleError naming the cycle
    assert len(order) == len(MODULES)


def test_layers_import_downwards_only():
    upward = []
    for name, deps in _graph().items():
        if name == "smaclite_dsr":  # the front door re-exports what users start with
            continue
        upward += [f"{name} -> {dep}" for dep in deps if dep != "smaclite_dsr" and _rank(dep) > _rank(name)]
    assert upward == []
    assert not any("smaclite_dsr" in deps for name, deps in _graph().items() if name != "smaclite_dsr.cli.__main__"), \
        "import from the module that defines a name, not from the package's front door"


def test_no_own_module_imported_inside_a_function():
    """The CLI's subcommands are imported on demand by the dispatcher (`cli/__init__.py`), the env makers
    by the front door's `__getattr__`, and a learner class by its registry entry's entry point
    (`learners.registry.LearnerEntry.cls`): the three lazy imports of the package's own modules (all by
    `importlib`, from the top down); every other module imports them at its top."""
    inside = []
    for name, tree in MODULES.items():
        for fn in ast.walk(tree):
            if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                inside += [f"{name}.{fn.name}: {t}" for node in ast.walk(fn) for t in _imported(node)]
        for node in tree.body:  # `if TYPE_CHECKING:` imports hide a cycle too
            if isinstance(node, ast.If):
                inside += [f"{name} (under an if): {t}" for sub in ast.walk(node) for t in _imported(sub)]
    assert inside == []


def _libraries(tree: ast.Module) -> set[str]:
    """The top-level names of every library a module imports (anywhere in it)."""
    libs = {a.name.split(".")[0] for node in ast.walk(tree) if isinstance(node, ast.Import) for a in node.names}
    return libs | {(node.module or "").split(".")[0] for node in ast.walk(tree)
                   if isinstance(node, ast.ImportFrom) and node.level == 0}


def test_only_the_extras_adapters_import_torchrl_or_benchmarl():
    """The core package never imports TorchRL, tensordict or BenchMARL, nor the two modules that do (the
    `torchrl` and `benchmarl` extras' adapters), so it runs without those extras installed; below the
    nets layer only those two import torch."""
    extra_libs = set().union(*EXTRA_ADAPTERS.values())
    found = {}
    for name, tree in MODULES.items():
        libs = _libraries(tree)
        if libs & extra_libs:
            found[name] = libs & extra_libs
    assert found == {m: libs & EXTRA_ADAPTERS[m] for m, libs in found.items()}  # each only its own extra's
    assert set(found) == set(EXTRA_ADAPTERS)
    users = {name for name, deps in _graph().items() for dep in deps if dep in EXTRA_ADAPTERS and name not in
             EXTRA_ADAPTERS}
    assert users == set()
    below_nets = {n for n in MODULES if n != "smaclite_dsr" and _rank(n) < LAYERS.index("nets")}
    torch_users = {n for n in below_nets if "torch" in _libraries(MODULES[n])}
    assert torch_users == set(EXTRA_ADAPTERS)  # DESIGN.md: envs and sight know nothing of torch


def test_the_front_door_loads_no_simulator_and_no_torch():
    """`import smaclite_dsr` registers every gymnasium id but loads no simulator (numba, pymunk,
    lbforaging, rware) and no torch; a maker asked for loads its envs then."""
    code = """
import sys, gymnasium, smaclite_dsr
heavy = ("numba", "pymunk", "lbforaging", "rware", "torch", "smaclite_dsr.envs")
print(*[m for m in heavy if m in sys.modules], sep=",")
ids = ("3m-v0", "scenario-v0", "8m_vs_9m-21s-v0", "lbf-10x10-4p-4f-coop-dsr10-v0")
print(all(f"smaclite_dsr/{i}" in gymnasium.registry for i in ids))
make_env = smaclite_dsr.make_env
print(make_env.__module__, "numba" in sys.modules, "torch" in sys.modules)
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.stdout.splitlines() == ["", "True", "smaclite_dsr.envs.factory True False"], out.stderr[-2000:]
    assert "make_env" in dir(smaclite_dsr)
    with pytest.raises(AttributeError, match="no attribute 'nothing_here'"):
        smaclite_dsr.nothing_here  # noqa: B018
