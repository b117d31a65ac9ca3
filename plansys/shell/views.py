"""Text of the ``get model ...`` and ``get problem ...`` answers.

Why PlanSys2's layout (``Types: 3`` then one tab-indented entry per line): users compare
the two terminals side by side and grep their outputs; the counts come first so a script
can read them. Where PlanSys2 prints only a name, plansys adds the parameter types (the
completion and the errors use them too).
"""

from __future__ import annotations

from plansys.pddl.model import DurativeActionDecl

__all__ = [
    "types_text",
    "predicates_text",
    "functions_text",
    "actions_text",
    "deriveds_text",
    "predicate_text",
    "function_text",
    "action_text",
    "derived_text",
    "instances_text",
    "facts_text",
    "fluents_text",
    "goal_text",
    "signature",
]


def signature(params) -> str:
    return " ".join(
        f"{p.name} - {p.types[0] if len(p.types) == 1 else '(either ' + ' '.join(p.types) + ')'}"
        for p in params
    )


def _head(title: str, n: int) -> list[str]:
    return [f"{title}: {n}"]


def types_text(de) -> str:
    d = de.domain
    rows = _head("Types", len(de.types()))
    for t in de.types():
        parent = d.types[t].parent
        rows.append(f"\t{t}" + (f" - {parent}" if parent and parent != "object" else ""))
    return "\n".join(rows)


def predicates_text(de) -> str:
    d = de.domain
    names = [n for n in d.predicates if n not in d.derived]
    rows = _head("Predicates", len(names))
    rows += [
        f"\t({n}{' ' + signature(d.predicates[n].params) if d.predicates[n].params else ''})" for n in names
    ]
    return "\n".join(rows)


def functions_text(de) -> str:
    d = de.domain
    rows = _head("Functions", len(d.functions))
    rows += [f"\t({n}{' ' + signature(f.params) if f.params else ''})" for n, f in d.functions.items()]
    return "\n".join(rows)


def actions_text(de) -> str:
    d = de.domain
    rows = _head("Actions", len(d.actions) + len(d.durative_actions))
    rows += [f"\t{n} (action)" for n in d.actions]
    rows += [f"\t{n} (durative action)" for n in d.durative_actions]
    return "\n".join(rows)


def deriveds_text(de) -> str:
    d = de.domain
    rows = _head("Derived predicates", len(d.derived))
    for n, rules in d.derived.items():
        rows.append(
            f"\t({n}{' ' + signature(rules[0].predicate.params) if rules[0].predicate.params else ''})"
        )
    return "\n".join(rows)


def _params(params) -> list[str]:
    return [f"Parameters: {len(params)}", *(f"\t{p.name} - {' | '.join(p.types)}" for p in params)]


def predicate_text(decl) -> str:
    return "\n".join(_params(decl.params))


def function_text(decl) -> str:
    return "\n".join(_params(decl.params))


def _formula(f) -> str:
    from plansys.pddl.writer import write_formula

    return write_formula(f)


def _effects(effects) -> str:
    from plansys.pddl.writer import write_effect

    if not effects:
        return "(and)"
    if len(effects) == 1:
        return write_effect(effects[0])
    return "(and " + " ".join(write_effect(e) for e in effects) + ")"


def action_text(decl) -> str:
    if isinstance(decl, DurativeActionDecl):
        from plansys.pddl.writer import write_expr

        dur = " ".join(f"({c.op} ?duration {write_expr(c.value)})" for c in decl.duration) or "(none)"
        rows = [
            "Type: durative-action",
            *_params(decl.params),
            f"Duration: {dur}",
            f"At start conditions: {_formula(decl.condition_start)}",
            f"Over all conditions: {_formula(decl.condition_overall)}",
            f"At end conditions: {_formula(decl.condition_end)}",
            f"At start effects: {_effects(decl.effects_start)}",
            f"At end effects: {_effects(decl.effects_end)}",
        ]
    else:
        rows = [
            "Type: action",
            *_params(decl.params),
            f"Preconditions: {_formula(decl.precondition)}",
            f"Effects: {_effects(decl.effects)}",
        ]
    return "\n".join(rows)


def derived_text(rules) -> str:
    rows = _params(rules[0].predicate.params)
    rows.append(f"Rules: {len(rules)}")
    rows += [f"\t{_formula(r.body)}" for r in rules]
    return "\n".join(rows)


def instances_text(pe) -> str:
    inst = pe.instances()
    rows = _head("Instances", len(inst))
    rows += [f"\t{n}\t{t}" for n, t in inst.items()]
    consts = pe.de.constants()
    if consts:
        rows.append(f"Constants: {len(consts)}")
        rows += [f"\t{n}\t{t}" for n, t in consts.items()]
    return "\n".join(rows)


def _sorted_texts(keys) -> list[str]:
    # format first, then sort the strings: sorting 10,000 tuples costs twice as much
    return sorted(["(" + " ".join(k) + ")" for k in keys])


def facts_text(pe) -> str:
    stored = _sorted_texts(pe.facts())
    rows = [*_head("Predicates", len(stored)), *stored]
    derived = _sorted_texts(pe.derived_facts())
    if derived:
        rows.append(f"Derived: {len(derived)}")
        rows += derived
    return "\n".join(rows)


def fluents_text(pe) -> str:
    from plansys.pddl.writer import format_number

    fl = pe.fluents()
    rows = _head("Functions", len(fl))
    rows += [f"(= ({' '.join(k)}) {format_number(v)})" for k, v in sorted(fl.items())]
    return "\n".join(rows)


def goal_text(pe) -> str:
    subs = pe.subgoal_texts()
    if not subs:
        return "Goal: (none)"
    return "Goal: " + pe.goal_text()
