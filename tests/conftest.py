"""Test-wide settings.

Under CI (``CI`` set in the environment) hypothesis runs derandomized, so a red CI is
always reproducible and never a roll of the dice; locally it explores new examples on
every run.
"""

from __future__ import annotations

import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, database=None, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")
