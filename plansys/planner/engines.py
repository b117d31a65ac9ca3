"""Named unified-planning engines, each with the compilations it needs.

Why compile per engine: every UP engine supports a different problem kind (Fast Downward
has no durative actions, tamer no disjunctions of some shapes, ...). Instead of refusing,
plansys applies UP's own compilers (timed-to-sequential, quantifiers / conditional
effects / disjunctions / negative conditions removal) until the engine supports the
problem, solves, maps the plan back through the compilers, and validates it with UP on the
*original* problem (engines have returned invalid plans). When a feature is still missing
the result is ``unsupported`` with a one-line reason.

:func:`solve_in_process` runs inside a warm worker (see :mod:`plansys.planner.worker`);
this module imports UP only inside functions, so :func:`available_engines` is cheap.
"""
from __future__ import annotations

import importlib.util
import time
from typing import Any

# engine name -> python module that provides it (a cheap "is it installed" check)
_KNOWN = {
    "tamer": "up_tamer",
    "aries": "up_aries",
    "fast-downward": "up_fast_downward",
    "fast-downward-opt": "up_fast_downward",
    "pyperplan": "up_pyperplan",
    "pyperplan-opt": "up_pyperplan",
}
ALIASES = {"fd": "fast-downward", "fastdownward": "fast-downward", "fast_downward": "fast-downward"}
TEMPORAL_ENGINES = ("aries", "tamer")
_NO_TIMEOUT = ("tamer", "pyperplan", "pyperplan-opt")  # they warn and ignore it: the worker enforces it

_TEMPORAL_FEATURES = {
    "CONTINUOUS_TIME",
    "DISCRETE_TIME",
    "INTERMEDIATE_CONDITIONS_AND_EFFECTS",
    "EXTERNAL_CONDITIONS_AND_EFFECTS",
    "TIMED_EFFECTS",
    "TIMED_GOALS",
    "DURATION_INEQUALITIES",
    "SELF_OVERLAPPING",
    "STATIC_FLUENTS_IN_DURATIONS",
    "FLUENTS_IN_DURATIONS",
    "REAL_TYPE_DURATIONS",
    "INT_TYPE_DURATIONS",
}
_METRIC_FEATURES = {
    "ACTIONS_COST",
    "FINAL_VALUE",
    "MAKESPAN",
    "PLAN_LENGTH",
    "OVERSUBSCRIPTION",
    "TEMPORAL_OVERSUBSCRIPTION",
    "STATIC_FLUENTS_IN_ACTIONS_COST",
    "FLUENTS_IN_ACTIONS_COST",
    "INT_NUMBERS_IN_ACTIONS_COST",
    "REAL_NUMBERS_IN_ACTIONS_COST",
}


def canonical_name(name: str) -> str:
    n = name.strip().lower()
    return ALIASES.get(n, n)


def available_engines(full: bool = False) -> list[str]:
    """Installed UP oneshot engines by name, without importing UP (unless ``full``).

    ``full=True`` asks UP's factory, which also lists engines from other installed UP
    integrations (costs the ~1.4 s UP import).
    """
    names = [n for n, mod in _KNOWN.items() if importlib.util.find_spec(mod) is not None]
    if full:
        names = sorted(set(names) | set(_factory_oneshot_names()))
    return sorted(names)


def _factory_oneshot_names() -> list[str]:
    from unified_planning.engines.mixins.oneshot_planner import OneshotPlannerMixin
    from unified_planning.shortcuts import get_environment

    env = get_environment()
    out = []
    for name in env.factory.engines:
        try:
            cls = env.factory.engine(name)
        except Exception:  # a broken integration must not break listing
            continue
        if isinstance(cls, type) and issubclass(cls, OneshotPlannerMixin) and "[" not in name:
            out.append(name)
    return out


def is_known_engine(name: str) -> bool:
    n = canonical_name(name)
    return n in available_engines() or n in _factory_oneshot_names()


def warm_up() -> None:
    """Import UP and the engine integrations once (what makes a worker 'warm')."""
    import unified_planning.engines.compilers  # noqa: F401
    import unified_planning.engines.compilers.timed_to_sequential  # noqa: F401
    from unified_planning.shortcuts import get_environment

    env = get_environment()
    env.credits_stream = None
    for n in available_engines():
        try:
            env.factory.engine(n)
        except Exception:
            pass


# ---------------------------------------------------------------------------
# Compilation pipeline
# ---------------------------------------------------------------------------
def _compilers():
    from unified_planning.engines.compilers import (
        ConditionalEffectsRemover,
        DisjunctiveConditionsRemover,
        NegativeConditionsRemover,
        QuantifiersRemover,
    )
    from unified_planning.engines.compilers.timed_to_sequential import TimedToSequential
    from unified_planning.engines.mixins.compiler import CompilationKind as CK

    return [
        (TimedToSequential, CK.TIMED_TO_SEQUENTIAL, _TEMPORAL_FEATURES),
        (QuantifiersRemover, CK.QUANTIFIERS_REMOVING, {"EXISTENTIAL_CONDITIONS", "UNIVERSAL_CONDITIONS", "FORALL_EFFECTS"}),
        (ConditionalEffectsRemover, CK.CONDITIONAL_EFFECTS_REMOVING, {"CONDITIONAL_EFFECTS"}),
        (DisjunctiveConditionsRemover, CK.DISJUNCTIVE_CONDITIONS_REMOVING, {"DISJUNCTIVE_CONDITIONS"}),
        (NegativeConditionsRemover, CK.NEGATIVE_CONDITIONS_REMOVING, {"NEGATIVE_CONDITIONS"}),
    ]


def _missing(engine_cls, kind) -> set[str]:
    return set(kind.features) - set(engine_cls.supported_kind().features)


def compile_for(engine_name: str, up_problem: Any, kind: Any = None) -> tuple[Any, list[Any], list[str], str]:
    """Compile ``up_problem`` until ``engine_name`` supports it.

    Returns ``(problem, compiler_results, steps, unsupported_reason)``; the reason is ''
    when the engine supports the final problem.
    """
    from unified_planning.shortcuts import get_environment

    cls = get_environment().factory.engine(engine_name)
    problem = up_problem
    results: list[Any] = []
    steps: list[str] = []
    kind = kind if kind is not None else problem.kind  # a kind walks the whole problem: compute once
    missing = _missing(cls, kind)
    if missing & _METRIC_FEATURES:
        # A satisficing answer beats 'unsupported': drop metrics the engine cannot optimise.
        problem = problem.clone()
        problem.clear_quality_metrics()
        steps.append("drop-metric")
        kind = problem.kind
        missing = _missing(cls, kind)
    for comp_cls, ck, feats in _compilers():
        if not missing:
            break
        if not (missing & feats):
            continue
        comp = comp_cls()
        if not comp.supports(kind):
            continue
        res = comp.compile(problem, ck)
        results.append(res)
        steps.append("timed_to_sequential" if comp_cls.__name__ == "TimedToSequential" else comp.name)
        problem = res.problem
        kind = problem.kind
        missing = _missing(cls, kind)
    reason = ""
    if missing:
        reason = f"{engine_name} does not support: {', '.join(sorted(f.lower() for f in missing))}"
    return problem, results, steps, reason


def _map_back(plan: Any, results: list[Any]) -> Any:
    for res in reversed(results):
        if res.plan_back_conversion is not None:
            plan = res.plan_back_conversion(plan)
        else:
            plan = plan.replace_action_instances(res.map_back_action_instance)
    return plan


# ---------------------------------------------------------------------------
# One solve
# ---------------------------------------------------------------------------
def solve_in_process(domain, problem, engine: str, timeout: float | None = None, reschedule: bool = True) -> dict:
    """Solve with one named UP engine in this process; returns a plain dict (picklable).

    Keys: ``status`` (solved / unsolvable / timeout / unsupported / error), ``message``,
    ``plan`` (list of PlanItem dicts, validated by UP on the original problem, or None),
    ``proof`` (an ``unsolvable`` that holds for the temporal problem too), ``steps``
    (compilations applied), ``engine_time_s``.
    """
    from unified_planning.engines import PlanGenerationResultStatus as S
    from unified_planning.shortcuts import get_environment

    from plansys.planner.up_convert import UnsupportedFeature, from_up_plan, to_up, to_up_plan
    from plansys.planner.up_validate import is_temporal_up, validate_up_plan

    get_environment().credits_stream = None
    engine = canonical_name(engine)
    out: dict = {"status": "error", "message": "", "plan": None, "proof": False, "steps": [], "engine_time_s": 0.0}
    try:
        up_problem, names = to_up(domain, problem)
    except UnsupportedFeature as exc:
        out.update(status="unsupported", message=str(exc))
        return out
    solve_problem, solve_names = up_problem, names
    try:
        cls = get_environment().factory.engine(engine)
        kind = up_problem.kind
        if "HIERARCHICAL_TYPING" in _missing(cls, kind):
            solve_problem, solve_names = to_up(domain, problem, flat_types=True)
            out["steps"] = ["flatten_types"]
            kind = None
    except UnsupportedFeature as exc:
        out.update(status="unsupported", message=str(exc))
        return out
    try:
        compiled, results, steps, reason = compile_for(engine, solve_problem, kind)
        steps = out["steps"] + steps
    except Exception as exc:  # UP compilers raise on kinds they cannot handle
        out.update(status="unsupported", message=f"{engine}: compilation failed: {type(exc).__name__}: {exc}")
        return out
    out["steps"] = steps
    if reason:
        out.update(status="unsupported", message=reason)
        return out
    sequentialised = "timed_to_sequential" in steps
    t0 = time.perf_counter()
    try:
        # The engine class is instantiated directly: UP's OneshotPlanner(name=...) factory
        # inspects the call stack for its credits banner (~13 ms per call, even silenced).
        planner = get_environment().factory.engine(engine)()
        try:
            kwargs = {"timeout": timeout} if timeout and engine not in _NO_TIMEOUT else {}
            res = planner.solve(compiled, **kwargs)
        finally:
            try:
                planner.destroy()
            except Exception:
                pass
    except Exception as exc:
        out.update(status="error", message=f"{engine} failed: {type(exc).__name__}: {exc}", engine_time_s=time.perf_counter() - t0)
        return out
    out["engine_time_s"] = time.perf_counter() - t0
    st = res.status
    if st in (S.SOLVED_SATISFICING, S.SOLVED_OPTIMALLY) and res.plan is not None:
        try:
            up_plan = _map_back(res.plan, results)
        except Exception as exc:
            out.update(status="error", message=f"{engine}: cannot map the plan back: {type(exc).__name__}: {exc}")
            return out
        plan = from_up_plan(up_plan, solve_names)
        if solve_problem is not up_problem:  # validate on the original, hierarchical problem
            try:
                up_plan = to_up_plan(plan, up_problem, names, is_temporal_up(up_problem))
            except UnsupportedFeature as exc:
                out.update(status="error", message=f"{engine}: plan does not map back: {exc}")
                return out
        ok, why, tried_tight = False, "", False
        if sequentialised and reschedule:
            # the rescheduled plan is what we want to return: validate it first, and the
            # engine's own (sequential) timing only when rescheduling did not work out
            from plansys.planner.reschedule import reschedule as do_reschedule

            try:
                tight = do_reschedule(domain, problem, plan)
                ok, why = validate_up_plan(up_problem, to_up_plan(tight, up_problem, names, True))
            except UnsupportedFeature as exc:
                ok, why = False, str(exc)
            tried_tight = True
            if ok:
                plan = tight
                out["steps"] = steps + ["reschedule"]
        if not ok:
            twhy = why
            ok, why = validate_up_plan(up_problem, up_plan)
            if not ok and tried_tight:
                why = f"{why}; rescheduled plan also invalid: {twhy}"
        if not ok:
            kind = "sequentialised plan" if sequentialised else "plan"
            out.update(status="error", message=f"{engine} returned a {kind} that UP's validator rejects: {why}")
            return out
        out.update(status="solved", plan=[it.model_dump() for it in plan.items])
        return out
    if st == S.UNSOLVABLE_PROVEN:
        out.update(status="unsolvable", proof=not sequentialised,
                   message="no plan exists" + (" for the sequentialised problem (required concurrency may still allow one)" if sequentialised else ""))
    elif st == S.UNSOLVABLE_INCOMPLETELY:
        out.update(status="unsolvable", proof=False, message=f"{engine} found no plan (incomplete search)")
    elif st == S.TIMEOUT:
        out.update(status="timeout", message=f"{engine} ran out of time")
    elif st == S.UNSUPPORTED_PROBLEM:
        out.update(status="unsupported", message=f"{engine} reports the problem unsupported")
    else:
        logs = "; ".join(str(lm.message) for lm in (res.log_messages or []))[:300]
        out.update(status="error", message=f"{engine}: {st.name.lower()} {logs}".strip())
    return out
