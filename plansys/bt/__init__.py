"""py_trees front-end: the study's behaviour trees and a plan -> tree bridge.

Importing this package does not import py_trees; its modules do, lazily where the CLI
could reach them.
"""
