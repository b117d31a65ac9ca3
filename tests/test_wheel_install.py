"""A wheel install works from any folder: the PDDL files and maps the commands need are package data.

The wheel is built from a copy of the source tree (building in place would leave a
``plansys.egg-info`` in the checkout that shadows the editable install's metadata),
installed without dependencies into a fresh venv that sees the test venv's
site-packages (for numpy, scipy, unified-planning ...) through a ``.pth`` line, and the
study's commands run from an empty folder.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
IGNORE = shutil.ignore_patterns(
    ".venv",
    ".git",
    "__pycache__",
    "build",
    "dist",
    "*.egg-info",
    "results",
    "out",
    ".pytest_cache",
    ".hypothesis",
    ".ruff_cache",
    "*.png",
)


def _run(argv: list[str], cwd: Path, env: dict, timeout: float = 120.0) -> subprocess.CompletedProcess:
    proc = subprocess.run(argv, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, f"{' '.join(argv)} failed ({proc.returncode}):\n{proc.stderr[-3000:]}"
    return proc


@pytest.fixture(scope="module")
def wheel_venv(tmp_path_factory) -> tuple[Path, dict]:
    tmp = tmp_path_factory.mktemp("wheel")
    src = tmp / "src"
    shutil.copytree(REPO, src, ignore=IGNORE)  # (pip needs the absolute path of the source below)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME")}
    _run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "-q",
            "--no-deps",
            "--no-build-isolation",
            "-w",
            "dist",
            str(src),
        ],
        tmp,
        env,
    )
    (wheel,) = (tmp / "dist").glob("plansys-*.whl")
    venv = tmp / "v"
    _run([sys.executable, "-m", "venv", "--without-pip", str(venv)], tmp, env)
    python = venv / "bin" / "python"
    purelib = _run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], tmp, env
    ).stdout.strip()
    # the dependencies come from this venv; plansys itself only from the wheel (the
    # editable install's finder lives in a .pth file that a .pth-added path does not run)
    Path(purelib, "_test_deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    _run(
        [sys.executable, "-m", "pip", "--python", str(python), "install", "-q", "--no-deps", str(wheel)],
        tmp,
        env,
    )
    empty = tmp / "empty"
    empty.mkdir()
    return venv, env


def test_the_installed_package_reads_its_pddl_from_site_packages(wheel_venv):
    venv, env = wheel_venv
    empty = venv.parent / "empty"
    code = (
        "import plansys, plansys.resources as r, plansys.apps.socialnav.pddl_mission as m;"
        "print(plansys.__file__); print(r.domain_file('social_nav.pddl')); print(m.DIALOG_PROBLEM)"
    )
    out = _run([str(venv / "bin" / "python"), "-c", code], empty, env).stdout.split()
    assert all(p.startswith(str(venv)) for p in out), out


def test_the_study_commands_run_from_an_empty_folder(wheel_venv):
    venv, env = wheel_venv
    empty = venv.parent / "empty"
    plansys = str(venv / "bin" / "plansys")
    quick = ["--quiet", "--no-plots", "--dwb-grid", "12x24"]  # the packaging is under test, not DWB
    _run([plansys, "experiment", "approach", "--trials", "2", *quick, "--out", "approach"], empty, env)
    dialog = [plansys, "experiment", "dialog", "--trials", "1", "--mission", "pddl", "--adaptive", *quick]
    _run([*dialog, "--out", "dialog"], empty, env)
    assert (empty / "approach" / "summary.json").is_file() and (empty / "dialog" / "trials.csv").is_file()
    out = _run([plansys, "bench", "reaction", "--repeats", "20"], empty, env).stdout
    assert "pddl first_command" in out and "bt first_command" in out


def test_plansys_run_finds_the_embedded_world_of_the_installed_app(wheel_venv):
    import json

    venv, env = wheel_venv
    python = venv / "bin" / "python"
    code = "import plansys.resources as r; print(r.domain_file('social_nav.pddl'), r.problem_file('approach.pddl'))"
    domain, problem = _run([str(python), "-c", code], venv.parent, env).stdout.split()
    out = _run([str(venv / "bin" / "plansys"), "run", domain, problem, "--json"], venv.parent / "empty", env)
    result = json.loads(out.stdout)
    assert result["status"] == "succeeded" and "tau" in result["metrics"]
