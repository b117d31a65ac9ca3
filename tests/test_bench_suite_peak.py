"""bench_planning_suite.py's peak memory of a run counts the child's own high-water mark: a
small problem solved between two of the parent's 20 ms RSS samples would otherwise be
measured below its peak (Kairos alone on IPC-style relay p01: sampled 18-24 MB, VmHWM 24.5);
and plansys is imported from bytecode, as installed, not compiled from source in every child
(this machine sets PYTHONDONTWRITEBYTECODE: ~2 MB more at a small problem's peak)."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

import bench_planning_suite as suite  # noqa: E402


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="Linux's VmHWM")
def test_a_result_carries_the_child_s_own_peak(capsys):
    block = bytearray(32 * 2**20)  # touched: resident
    block[::4096] = b"x" * len(block[::4096])
    suite._emit("RESULT", {"status": "solved"})
    tag, _, body = capsys.readouterr().out.partition(" ")
    got = json.loads(body)
    assert tag == "RESULT" and got["status"] == "solved"
    assert 32.0 <= got["peak_mb"] <= suite._own_peak_mb()
    del block


def test_other_lines_are_left_as_they_are(capsys):
    suite._emit("READY", {"read_s": 0.1})
    assert json.loads(capsys.readouterr().out.partition(" ")[2]) == {"read_s": 0.1}


def test_plansys_is_compiled_to_bytecode_for_the_children(tmp_path, monkeypatch):
    # (a stand-in tree: the repository's own files are left as they are)
    (tmp_path / "benchmarks").mkdir()
    (tmp_path / "plansys").mkdir()
    source = tmp_path / "plansys" / "model.py"
    source.write_text("X = 1\n")
    monkeypatch.setattr(suite, "HERE", tmp_path / "benchmarks")
    said = suite._compile_packages(None)
    cached = Path(importlib.util.cache_from_source(str(source)))
    assert cached.exists() and "bytecode" in said
