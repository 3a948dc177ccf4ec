"""The documentation site (mkdocs.yml, docs/): its generated pages say what the code has, and it builds with
--strict, studies included, from a copy with a temporary research/ folder."""

from __future__ import annotations

import importlib.util
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import typer

ROOT = Path(__file__).resolve().parents[1]
pytest.importorskip("mkdocs")


def _hooks():
    spec = importlib.util.spec_from_file_location("docs_hooks", ROOT / "docs" / "hooks.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_config_reference_has_every_field_of_every_model():
    import cpgctl.config as config
    from pydantic import BaseModel

    hooks = _hooks()
    page = hooks.config_reference()
    models = {model for _, model, _ in hooks.config_models()}
    exported = [getattr(config, n) for n in config.__all__]
    assert {m for m in exported if isinstance(m, type) and issubclass(m, BaseModel)} <= models
    assert set(config.KINDS.values()) <= models
    for model in models:
        section = page.split(f"## {model.__name__} ", 1)[1].split("\n## ", 1)[0]
        for name in model.model_fields:
            assert f"| `{name}` |" in section, (model.__name__, name)
    robot = page.split("## RobotConfig ", 1)[1].split("\n## ", 1)[0]
    assert "| `servo_kp` | float | `15` | 0 &lt; x ≤ 1000 |" in robot
    modulation = page.split("## ModulationConfig ", 1)[1].split("\n## ", 1)[0]
    assert "sigma\\_e must be positive" in modulation  # a check across fields, from the validator's message


def test_cli_reference_has_every_command_and_option():
    from cpgctl.cli.app import app

    page = _hooks().cli_reference()

    def walk(command, path):
        yield path, command
        for name, sub in getattr(command, "commands", {}).items():
            yield from walk(sub, [*path, name])

    commands = list(walk(typer.main.get_command(app), ["cpgctl"]))
    assert len(commands) > 10
    for path, command in commands:
        section = page.split(f"# {' '.join(path)}\n", 1)[1].split("\n#", 1)[0]
        for param in command.params:
            if param.param_type_name == "option" and not param.hidden:
                assert f"`{param.opts[0]}" in section, (path, param.opts)


def test_study_links_are_rewritten_for_the_site(tmp_path):
    hooks = _hooks()
    repo = tmp_path
    (repo / "docs").mkdir()
    (repo / "docs" / "protocol.md").write_text("# p\n")
    study = repo / "research" / "alpha"
    study.mkdir(parents=True)
    (study / "README.md").write_text("# alpha\n")
    (repo / "research" / "beta").mkdir()
    (repo / "research" / "beta" / "README.md").write_text("# beta\n")
    text = ("See [the protocol](../../docs/protocol.md#1-robot), [beta](../beta/README.md), "
            "![fig](fig.png), [code](../../cpgctl/neuro/rbf.py) and [web](https://example.org).\n"
            "```\n[kept](../../cpgctl/x.py)\n```\n")
    out = hooks.rewrite_links(text, study / "README.md", repo, repo / "docs", "studies/alpha/README.md")
    assert "[the protocol](../../protocol.md#1-robot)" in out
    assert "[beta](../../studies/beta/README.md)" in out
    assert "![fig](../../studies/alpha/fig.png)" in out
    assert "code (`cpgctl/neuro/rbf.py`)" in out
    assert "[web](https://example.org)" in out and "[kept](../../cpgctl/x.py)" in out


def _copy_site(tmp_path: Path) -> Path:
    site = tmp_path / "repo"
    site.mkdir()
    shutil.copy(ROOT / "mkdocs.yml", site / "mkdocs.yml")
    for folder in ("docs", "configs"):
        shutil.copytree(ROOT / folder, site / folder, ignore=shutil.ignore_patterns("__pycache__"))
    return site


def _build(repo: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    # not -q: mkdocs --strict counts the warnings it prints, and -q prints none (a broken link would pass)
    return subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-d", str(repo / "site")],
                          cwd=repo, env=env, capture_output=True, text=True)


def test_site_builds_strict_with_the_studies_there_are(tmp_path):
    """Two studies in a temporary research/ become pages under Studies with their figure (none gives an index
    that says so); a study that links to a page the site does not have fails the strict build."""
    assert "No study is in this checkout" in _hooks().studies_index([])
    repo = _copy_site(tmp_path)

    for name, title in (("sync-demo", "A synchronisation demo"), ("gait-demo", "A gait demo")):
        study = repo / "research" / name
        study.mkdir(parents=True)
        (study / "README.md").write_text(
            f"# {title}\n\nWhat it asks, in one paragraph.\n\n![result](result.png)\n\n"
            "Protocol: [§7](../../docs/protocol.md). Driver: [run.py](run.py).\n")
        (study / "result.png").write_bytes(b"\x89PNG\r\n\x1a\n")
        (study / "run.py").write_text("print('study')\n")
        (study / "__pycache__").mkdir()
    done = _build(repo)
    assert done.returncode == 0, done.stderr
    site = repo / "site"
    index = (site / "studies" / "index.html").read_text()
    assert "A synchronisation demo" in index and "What it asks, in one paragraph." in index
    page = (site / "studies" / "sync-demo" / "index.html").read_text()
    assert 'src="result.png"' in page and (site / "studies" / "sync-demo" / "result.png").is_file()
    assert "A gait demo" in (site / "index.html").read_text()  # in the nav of every page
    for page in ("config", "cli", "shipped-configs"):
        assert (site / "reference" / page / "index.html").is_file()
    assert "phantomx" in (site / "reference" / "shipped-configs" / "index.html").read_text()

    (repo / "research" / "gait-demo" / "README.md").write_text("# A gait demo\n\n[missing](notes.md)\n")
    done = _build(repo)
    assert done.returncode != 0 and "notes.md" in done.stderr and "gait-demo/README.md" in done.stderr


def test_readme_is_a_short_guide_whose_links_resolve():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(readme.splitlines()) <= 200
    links = re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", readme)
    local = [link for link in links if not re.match(r"^[a-z]+:", link)]
    assert len(local) > 10
    assert [link for link in local if not (ROOT / link).exists()] == []
