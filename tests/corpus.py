"""Locating the shared PlanSys2 corpus (../shared/corpus/plansys2 beside the checkout)."""
from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
CORPUS = REPO.parent / "shared" / "corpus" / "plansys2"


def corpus_dir() -> Path:
    """The corpus folder, or skip the calling test when this checkout has none beside it."""
    if not CORPUS.is_dir():
        pytest.skip("../shared/corpus/plansys2 is absent")
    return CORPUS


def corpus_file(name: str) -> Path:
    """One corpus file by its short name, e.g. 'plansys2_planner__test__pddl__domain_simple.pddl'."""
    return corpus_dir() / name


def corpus_pddl_files() -> list[Path]:
    return sorted(p for p in CORPUS.glob("*.pddl")) if CORPUS.is_dir() else []
