"""One semantics for conditions, effects, derived predicates and plans.

Public API (standard library only; import the submodules directly in hot code):

* :class:`~plansys.semantics.state.State`, :class:`~plansys.semantics.state.Universe`
* :func:`~plansys.semantics.evaluator.compile_condition` -> :class:`~plansys.semantics.evaluator.Condition`
* :func:`~plansys.semantics.effects.compile_effects` -> :class:`~plansys.semantics.effects.EffectProgram`,
  :class:`~plansys.semantics.effects.Changes`
* :class:`~plansys.semantics.derived.DerivedPredicates`
* :func:`~plansys.semantics.validate.validate_plan` -> :class:`~plansys.semantics.validate.ValidationReport`
"""

from plansys.semantics.derived import DerivedPredicates
from plansys.semantics.effects import (
    Changes,
    ConflictingEffectsError,
    EffectError,
    EffectProgram,
    compile_effects,
)
from plansys.semantics.evaluator import Condition, compile_condition
from plansys.semantics.state import State, Universe
from plansys.semantics.validate import ValidationReport, validate_plan

__all__ = [
    "State",
    "Universe",
    "Condition",
    "compile_condition",
    "EffectProgram",
    "Changes",
    "compile_effects",
    "EffectError",
    "ConflictingEffectsError",
    "DerivedPredicates",
    "ValidationReport",
    "validate_plan",
]
