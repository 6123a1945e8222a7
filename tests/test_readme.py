"""The README's Python quick start runs as written."""
import re
from pathlib import Path


def test_readme_quick_start_runs():
    text = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    block = re.search(r"## Quick start\n\n```python\n(.*?)```", text, re.S)
    assert block, "README.md lost its quick start block"
    namespace: dict = {}
    exec(compile(block.group(1), "README.md quick start", "exec"), namespace)
    assert namespace["obs"].shape == (32, 5, 55) and namespace["state"].shape == (32, 275)  # the VecEnv part
    assert namespace["info"]["episode"]["length"] >= 1  # the single-env episode ran to its end
    assert namespace["vec"].sight_range.tolist()[:4] == [3, 6, 9, 12]


def test_readme_gymnasium_example_runs(monkeypatch):
    root = Path(__file__).resolve().parent.parent
    text = (root / "README.md").read_text()
    block = re.search(r"\*\*Gymnasium and EPyMARL\.\*\*.*?```python\n(.*?)```", text, re.S)
    assert block, "README.md lost its gymnasium example"
    monkeypatch.chdir(root)  # the example names a scenario file by its path from the repository root
    namespace: dict = {}
    exec(compile(block.group(1), "README.md gymnasium example", "exec"), namespace)
    assert len(namespace["obs"]) == 8 and namespace["info"]["action_mask"].shape == (8, 14)
    assert namespace["env"].unwrapped.sight_range == 6 and namespace["mine"].unwrapped.episode_limit == 40
