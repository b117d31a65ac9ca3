"""The PDDL files plansys ships, found the same way in a checkout, an editable and a wheel install.

Why importlib.resources: the top-level ``domains/`` and ``problems/`` folders are installed
as the data packages ``plansys.domains`` and ``plansys.problems`` (see setup.py), so a
command that needs ``social_nav.pddl`` must not look for it relative to the source tree or
the working directory. Packages are installed as plain folders (never zipped), so the
returned paths are real files that error messages can name.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path


def _file(package: str, name: str) -> Path:
    from plansys.errors import ConfigError

    path = Path(str(files(package).joinpath(name)))
    if not path.is_file():
        raise ConfigError(f"plansys is missing its data file {package}/{name} (looked in {path})")
    return path


def domain_file(name: str) -> Path:
    """Path of a shipped domain, e.g. ``domain_file("social_nav.pddl")``."""
    return _file("plansys.domains", name)


def problem_file(name: str) -> Path:
    """Path of a shipped problem, e.g. ``problem_file("approach.pddl")``."""
    return _file("plansys.problems", name)
