"""The study's processes let OpenBLAS's idle threads sleep almost at once (results unchanged).

OpenBLAS reads ``OPENBLAS_THREAD_TIMEOUT`` when numpy loads it; importing the study package
sets it (2^18 cycles) unless the environment has a value, before any study module imports
numpy. The number of BLAS threads, which decides how a solve splits its work and therefore
its last bits, stays what it was.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

PROBE = (
    "import json, os, sys\n"
    "import plansys.apps.socialnav.experiments\n"
    "numpy_first = 'numpy' in sys.modules\n"
    "from plansys.apps.socialnav import scenarios\n"
    "from threadpoolctl import threadpool_info\n"
    "threads = [i['num_threads'] for i in threadpool_info() if i['internal_api'] == 'openblas']\n"
    "print(json.dumps({'timeout': os.environ.get('OPENBLAS_THREAD_TIMEOUT'),\n"
    "                  'numpy_before_study': numpy_first, 'threads': threads}))\n"
)
BARE = (
    "import json\nimport numpy\nfrom threadpoolctl import threadpool_info\n"
    "print(json.dumps([i['num_threads'] for i in threadpool_info() if i['internal_api'] == 'openblas']))\n"
)


def _run(code: str, **env: str) -> object:
    clean = {k: v for k, v in os.environ.items() if k != "OPENBLAS_THREAD_TIMEOUT"}
    out = subprocess.run(
        [sys.executable, "-c", code], env=clean | env, capture_output=True, text=True, check=True
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_importing_the_study_sets_the_timeout_before_numpy_loads():
    got = _run(PROBE)
    assert got["timeout"] == "18"
    assert got["numpy_before_study"] is False  # set before OpenBLAS could read it


def test_a_timeout_in_the_environment_wins():
    assert _run(PROBE, OPENBLAS_THREAD_TIMEOUT="25")["timeout"] == "25"


def test_the_number_of_blas_threads_is_unchanged():
    assert _run(PROBE)["threads"] == _run(BARE)
