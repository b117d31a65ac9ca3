"""Skills are plugins: discovered through entry points, loaded lazily, errors name the plugin."""

from __future__ import annotations

from pathlib import Path

import pytest

from plansys.errors import PluginError
from plansys.skills_api import Skill, SkillRegistry


def _dist(tmp_path: Path, name: str, entry_lines: str, modules: dict[str, str] | None = None) -> Path:
    """An install-free distribution: a *.dist-info with entry_points.txt on a sys.path entry."""
    info = tmp_path / f"{name}-0.1.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[plansys.skills]\n" + entry_lines)
    for mod, text in (modules or {}).items():
        (tmp_path / f"{mod}.py").write_text(text)
    return tmp_path


def test_installed_skills_are_discovered_without_importing_them():
    reg = SkillRegistry.discover()
    assert {"navigation", "dialog"} <= set(reg.names())


def test_a_skill_registered_by_a_distribution_is_found_and_instantiated(tmp_path, monkeypatch):
    _dist(
        tmp_path,
        "hello_skill",
        "hello = hello_mod:HelloSkill\n",
        {
            "hello_mod": "from plansys.skills_api import Skill\n"
            "class HelloSkill(Skill):\n    name = 'hello'\n"
            "    def greet(self):\n        return 'hi ' + self.config['who']\n"
        },
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    reg = SkillRegistry.discover()
    skill = reg.create("hello", None, who="jack")
    assert isinstance(skill, Skill) and skill.greet() == "hi jack"


def test_an_entry_point_whose_module_is_missing_names_the_plugin(tmp_path, monkeypatch):
    _dist(tmp_path, "broken_skill", "broken = no_such_module_xyz:Thing\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    reg = SkillRegistry.discover()
    with pytest.raises(PluginError) as err:
        reg.get("broken")
    msg = str(err.value)
    assert "'broken'" in msg and "no_such_module_xyz:Thing" in msg and "broken_skill" in msg


def test_an_entry_point_that_names_a_non_class_is_rejected(tmp_path, monkeypatch):
    _dist(tmp_path, "notaclass_skill", "notaclass = nac_mod:VALUE\n", {"nac_mod": "VALUE = 42\n"})
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(PluginError, match="'notaclass'.*must name a class"):
        SkillRegistry.discover().get("notaclass")


def test_a_skill_whose_constructor_fails_names_the_plugin():
    class Exploding(Skill):
        def __init__(self, world=None, **config):
            raise RuntimeError("no camera")

    reg = SkillRegistry()
    reg.register("camera", Exploding)
    with pytest.raises(PluginError, match="'camera'.*failed to start: RuntimeError: no camera"):
        reg.create("camera")


def test_asking_for_an_unknown_skill_lists_the_known_ones():
    reg = SkillRegistry()
    reg.register("beep", Skill)
    with pytest.raises(PluginError, match=r"no skill plugin named 'lidar' \(known skills: beep\)"):
        reg.get("lidar")
