"""An entry-point target whose import crashes (tests/test_executor_plugins.py)."""

raise RuntimeError("plugin import exploded")
