"""The README and the pages under docs/: their Python examples run as written, every relative link
resolves (files and #anchors), the mkdocs site lists every page and builds strictly, and
docs/architecture.md names only modules and functions that exist."""
import ast
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
PACKAGE = ROOT / "smaclite_dsr"
PAGES = [ROOT / "README.md", *sorted(DOCS.glob("*.md"))]
"""What a reader lands on: the README and the site's own pages (docs/results/<study>/ reports are
checked by the strict mkdocs build)."""

FENCE = re.compile(r"^```.*?^```", re.S | re.M)
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")


def prose(text: str) -> str:
    """The text without fenced code blocks and inline code, where a bracket is not a link."""
    return re.sub(r"`[^`\n]*`", "", FENCE.sub("", text))


def slug(heading: str) -> str:
    """The anchor of a heading, as GitHub and Python-Markdown's toc both make it for plain headings."""
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", heading).replace("`", "").strip().lower()
    return re.sub(r"[^\w\- ]", "", text).replace(" ", "-")


def anchors(path: Path) -> set[str]:
    return {slug(h) for h in re.findall(r"^#{1,6} (.+)$", FENCE.sub("", path.read_text()), re.M)}


def code_block(path: Path, after: str, language: str = "python") -> str:
    """The first fenced block of `language` after the line `after` in the page."""
    block = re.search(re.escape(after) + r".*?```" + language + r"\n(.*?)```", path.read_text(), re.S)
    assert block, f"{path.relative_to(ROOT)} lost its {language} block after {after!r}"
    return block.group(1)


def test_readme_quick_start_runs():
    block = code_block(ROOT / "README.md", "## Quick start")
    assert code_block(DOCS / "index.md", "## Quick start") == block, \
        "docs/index.md's quick start differs from the README's"
    namespace: dict = {}
    exec(compile(block, "README.md quick start", "exec"), namespace)
    assert namespace["obs"].shape == (32, 5, 55) and namespace["state"].shape == (32, 275)  # the VecEnv part
    assert namespace["info"]["episode"]["length"] >= 1  # the single-env episode ran to its end
    assert namespace["vec"].sight_range.tolist()[:4] == [3, 6, 9, 12]


def test_readme_gymnasium_example_runs(monkeypatch):
    block = code_block(DOCS / "environments.md", "## Gymnasium ids")
    monkeypatch.chdir(ROOT)  # the example names a scenario file by its path from the repository root
    namespace: dict = {}
    exec(compile(block, "docs/environments.md gymnasium example", "exec"), namespace)
    assert len(namespace["obs"]) == 8 and namespace["info"]["action_mask"].shape == (8, 14)
    assert namespace["env"].unwrapped.sight_range == 6 and namespace["mine"].unwrapped.episode_limit == 40


def test_set_up_commands_are_the_ones_ci_runs():
    text = (ROOT / "README.md").read_text()
    test_command = code_block(ROOT / "README.md", "The second installs the test extra", "bash").strip()
    assert test_command in text and test_command.endswith("python -m pytest")
    assert (ROOT / ".ci/run").read_text().strip().splitlines()[-1] == test_command


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_resolve(page):
    broken = []
    for target in LINK.findall(prose(page.read_text())):
        if re.match(r"[a-z]+:", target):  # https:, mailto:
            continue
        path, _, anchor = target.partition("#")
        dest = (page.parent / path).resolve() if path else page
        if not dest.exists():
            broken.append(f"{target}: no such file")
        elif anchor and dest.suffix == ".md" and anchor not in anchors(dest):
            broken.append(f"{target}: no heading with anchor #{anchor} in {dest.relative_to(ROOT)}")
    assert not broken, f"{page.relative_to(ROOT)}: " + "; ".join(broken)


def test_relative_link_check_sees_a_broken_link(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("# Title\n\n[ok](#title) [bad](#nothing) `[not a link](x.md)`\n")
    assert anchors(page) == {"title"}
    assert LINK.findall(prose(page.read_text())) == ["#title", "#nothing"]
    assert slug("Both cores for one PPO run") == "both-cores-for-one-ppo-run"
    assert slug("DSR in the env against the package's DSR") == "dsr-in-the-env-against-the-packages-dsr"


def nav_files(nav) -> list[str]:
    if isinstance(nav, str):
        return [nav]
    if isinstance(nav, dict):
        return [f for value in nav.values() for f in nav_files(value)]
    return [f for item in nav for f in nav_files(item)]


def test_mkdocs_nav_lists_every_page():
    config = yaml.safe_load((ROOT / "mkdocs.yml").read_text())
    assert config["docs_dir"] == "docs"
    listed = nav_files(config["nav"])
    assert len(listed) == len(set(listed)), f"a page is listed twice: {listed}"
    assert sorted(listed) == sorted(p.name for p in DOCS.glob("*.md"))


def test_mkdocs_builds_strictly(tmp_path):
    pytest.importorskip("mkdocs", reason="mkdocs is not installed (pip install -e '.[docs]')")
    done = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path / "site")],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-3000:]
    assert (tmp_path / "site" / "architecture" / "index.html").exists()


TOP_LEVEL = {p.stem for p in PACKAGE.iterdir() if (p.suffix == ".py" or (p / "__init__.py").exists())} - {"__init__"}
DOTTED = re.compile(r"^(?:smaclite_dsr\.)?(?:" + "|".join(sorted(TOP_LEVEL)) + r")(?:\.\w+)+$")


def resolves(dotted: str) -> bool:
    """`envs.combat.features.compute_obs`, `train.loop.Run.step`: the longest prefix that is a module of the
    package, then each further name defined (def, class, assignment, import) in the one before."""
    parts = dotted.removeprefix("smaclite_dsr.").split(".")
    for k in range(len(parts), 0, -1):
        base = PACKAGE.joinpath(*parts[:k])
        module = base / "__init__.py" if base.is_dir() else base.with_suffix(".py")
        if module.exists():
            break
    else:
        return False
    scope = ast.parse(module.read_text()).body
    for name in parts[k:]:
        found = None
        for node in scope:
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                names = [node.name]
            elif isinstance(node, ast.Assign):
                names = [t.id for t in node.targets if isinstance(t, ast.Name)]
            elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
                names = [node.target.id]
            elif isinstance(node, (ast.Import, ast.ImportFrom)):
                names = [a.asname or a.name for a in node.names]
            else:
                names = []
            if name in names:
                found = node
        if found is None:
            return False
        scope = getattr(found, "body", [])
    return True


def test_architecture_names_only_what_exists():
    spans = re.findall(r"`([^`\n]+)`", (DOCS / "architecture.md").read_text())
    names = [s for s in spans if DOTTED.match(s)]
    paths = [s for s in spans if re.fullmatch(r"[\w.*-]+(/[\w.*-]*)+", s) or re.fullmatch(r"[\w-]+\.(py|yaml)", s)]
    assert len(names) > 80 and len(paths) > 15  # the page names the code it maps
    missing = [n for n in names if not resolves(n)]
    missing += [p for p in paths if not list(ROOT.glob(p.rstrip("/")))]
    assert not missing, f"docs/architecture.md names what the tree does not hold: {missing}"


def test_architecture_check_rejects_a_stale_name():
    assert resolves("envs.combat.features.compute_obs") and resolves("train.loop.Run.step")
    assert resolves("learners.registry.LEARNERS") and resolves("sight.base.ReturnWindow.means")
    assert not resolves("envs.combat.features.compute_observations")
    assert not resolves("train.loop.Run.no_such_method") and not resolves("envs.no_such_module.f")


def test_readme_command_line_block_parses():
    """Every command of the README's command-line block is one `smaclite-train` accepts (parsed, not run)."""
    from smaclite_dsr import cli

    lines = code_block(ROOT / "README.md", "## The command line", "bash").splitlines()
    commands = [shlex.split(line, comments=True) for line in lines]
    assert len(commands) >= 8 and all(c[0] == "smaclite-train" for c in commands)
    for argv in (c[1:] for c in commands):
        if "-h" in argv:
            continue  # prints the settings and exits
        name = argv[0] if argv[0] in cli.SUBCOMMANDS else ""
        module, _, help_text = cli.SUBCOMMANDS[name] if name else cli.TRAIN
        cli._parser(name, module, help_text).parse_args(argv[1:] if name else argv)
