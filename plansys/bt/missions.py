"""The study's behaviour trees, built from the leaves in :mod:`plansys.bt.leaves`.

* Scenario 1 (approach and return): ``Sequence[Approach person, Return home]``.
* Scenario 2 (dialog): the dialog branch runs *in parallel* with the approach, as in the
  study's trees, so a request heard while the robot is still approaching is served as soon
  as it arrives: ``Sequence[Parallel(all)[Approach person, ServeRequests], Return home?]``.
"""

from __future__ import annotations

from typing import Any

import py_trees

from plansys.bt import leaves


def approach_and_return(
    world: Any, person: str = "person1", home: str = "home"
) -> py_trees.behaviour.Behaviour:
    return py_trees.composites.Sequence(
        "Approach and return",
        memory=True,
        children=[leaves.approach(world, person), leaves.return_to(world, home)],
    )


def dialog(
    world: Any, person: str = "person1", adaptive: bool = True, home: str | None = None
) -> py_trees.behaviour.Behaviour:
    interact = py_trees.composites.Parallel(
        "Interact",
        policy=py_trees.common.ParallelPolicy.SuccessOnAll(synchronise=True),
        children=[leaves.approach(world, person), leaves.ServeRequests(world, person, adaptive)],
    )
    children: list[py_trees.behaviour.Behaviour] = [interact]
    if home is not None:
        children.append(leaves.return_to(world, home))
    return py_trees.composites.Sequence("Dialog mission", memory=True, children=children)
