"""The py_trees blackboard is process-wide: every test of a module that imports this
fixture (``from tests.blackboard import _clean_blackboard``) starts and ends with it empty."""

from __future__ import annotations

import pytest


@pytest.fixture(autouse=True)
def _clean_blackboard():
    import py_trees

    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()
