"""py_trees front-end: a plan -> tree bridge and a runner that ticks a tree on a clock.

Importing this package does not import py_trees; its modules do, lazily where the CLI
could reach them. Application trees (e.g. the social-navigation study's) live with their
application (``plansys.apps.socialnav.bt_missions``).
"""
