"""Property: the plansys evaluator and unified-planning agree on random formulas and states.

The domain: type ``t`` with objects a, b, c (plus a subtype ``s`` holding d); predicates
``(p ?x - t)``, ``(q ?x ?y - t)``, ``(r)``; numeric fluents ``(f ?x - t)`` and ``(g)``.
Formulas are random trees of and/or/not/imply/exists/forall/=/comparisons with
arithmetic; states are random fact sets and fluent values (some fluents undefined, some
divisors zero). UP's answer comes from ``StateEvaluator.evaluate`` on a ``UPState``; an
exception there (undefined fluent, division by zero) counts as "not satisfied", which
is the documented plansys semantics. Values are dyadic (…, 0.5, 1, 2, 4) so float and
Fraction arithmetic agree exactly.
"""

from __future__ import annotations

from fractions import Fraction

from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from plansys.pddl.model import (
    And,
    Atom,
    BinaryOp,
    Compare,
    Equals,
    Exists,
    FluentExpr,
    Forall,
    Imply,
    Negate,
    Not,
    Number,
    ObjectRef,
    Or,
    Parameter,
    Variable,
)
from plansys.semantics.effects import compile_effects
from plansys.semantics.evaluator import compile_condition
from plansys.semantics.state import State, Universe

OBJS = ("a", "b", "c", "d")
UNIVERSE = Universe({"t": "object", "s": "t"}, {"a": "t", "b": "t", "c": "t", "d": "s"})
SETTINGS = settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])


# ---------------------------------------------------------------------------- UP side
class _Up:
    """A UP problem mirroring the test domain, built once."""

    def __init__(self) -> None:
        import unified_planning.shortcuts as up
        from unified_planning.model.walkers.state_evaluator import StateEvaluator

        self.up = up
        up.get_environment().credits_stream = None
        t = up.UserType("t")
        s = up.UserType("s", t)
        self.types = {"t": t, "s": s}
        self.pb = up.Problem("prop")
        self.p = up.Fluent("p", up.BoolType(), x=t)
        self.q = up.Fluent("q", up.BoolType(), x=t, y=t)
        self.r = up.Fluent("r", up.BoolType())
        self.f = up.Fluent("f", up.RealType(), x=t)
        self.g = up.Fluent("g", up.RealType())
        for fl in (self.p, self.q, self.r):
            self.pb.add_fluent(fl, default_initial_value=False)
        self.pb.add_fluent(self.f)
        self.pb.add_fluent(self.g)
        self.objs = {}
        for name in OBJS:
            o = up.Object(name, s if name == "d" else t)
            self.objs[name] = o
            self.pb.add_object(o)
        self.evaluator = StateEvaluator

    def term(self, t, env):
        if isinstance(t, Variable):
            return env[t.name]
        return self.up.ObjectExp(self.objs[t.name])

    def expr(self, e, env):
        up = self.up
        if isinstance(e, Number):
            return up.Real(Fraction(e.value))
        if isinstance(e, FluentExpr):
            fl = {"f": self.f, "g": self.g}[e.name]
            return fl(*(self.term(a, env) for a in e.args))
        if isinstance(e, BinaryOp):
            op = {"+": up.Plus, "-": up.Minus, "*": up.Times, "/": up.Div}[e.op]
            return op(self.expr(e.left, env), self.expr(e.right, env))
        if isinstance(e, Negate):
            return up.Minus(up.Real(Fraction(0)), self.expr(e.arg, env))
        raise TypeError(e)

    def formula(self, f, env):
        up = self.up
        if isinstance(f, Atom):
            fl = {"p": self.p, "q": self.q, "r": self.r}[f.predicate]
            return fl(*(self.term(a, env) for a in f.args))
        if isinstance(f, Equals):
            return up.Equals(self.term(f.left, env), self.term(f.right, env))
        if isinstance(f, Compare):
            a, b = self.expr(f.left, env), self.expr(f.right, env)
            return {"<": up.LT, "<=": up.LE, "=": up.Equals, ">=": up.GE, ">": up.GT}[f.op](a, b)
        if isinstance(f, Not):
            return up.Not(self.formula(f.arg, env))
        if isinstance(f, And):
            return up.And(*(self.formula(a, env) for a in f.args)) if f.args else up.TRUE()
        if isinstance(f, Or):
            return up.Or(*(self.formula(a, env) for a in f.args)) if f.args else up.FALSE()
        if isinstance(f, Imply):
            return up.Implies(self.formula(f.antecedent, env), self.formula(f.consequent, env))
        if isinstance(f, (Exists, Forall)):
            inner = dict(env)
            vs = []
            for p in f.params:
                v = up.Variable(p.name[1:] + str(len(env)), self.types[p.types[0]])
                inner[p.name] = up.VariableExp(v)
                vs.append(v)
            body = self.formula(f.body, inner)
            return (up.Exists if isinstance(f, Exists) else up.Forall)(body, *vs)
        raise TypeError(f)

    def holds(self, formula, facts, fluents) -> bool:
        from unified_planning.exceptions import UPUsageError
        from unified_planning.model.state import UPState

        up = self.up
        values = {}
        for key in facts:
            fl = {"p": self.p, "q": self.q, "r": self.r}[key[0]]
            values[fl(*(self.objs[a] for a in key[1:]))] = up.TRUE()
        for key, v in fluents.items():
            fl = {"f": self.f, "g": self.g}[key[0]]
            values[fl(*(self.objs[a] for a in key[1:]))] = up.Real(Fraction(v))
        state = UPState(values, self.pb)
        se = self.evaluator(self.pb)  # fresh: an exception leaves a StateEvaluator unusable
        try:
            return se.evaluate(self.formula(formula, {}), state).bool_constant_value()
        except (UPUsageError, ZeroDivisionError, AssertionError):
            return False  # undefined fluent / x/0 (int) / x/0 (real, UP asserts) -> not satisfied


_UP: _Up | None = None


def up_side() -> _Up:
    global _UP
    if _UP is None:
        _UP = _Up()
    return _UP


# ---------------------------------------------------------------------------- strategies
def terms(vars_: tuple[str, ...]):
    choices = [st.sampled_from([ObjectRef(o) for o in OBJS])]
    if vars_:
        choices.append(st.sampled_from([Variable(v) for v in vars_]))
    return st.one_of(*choices)


def num_exprs(vars_: tuple[str, ...], depth: int = 2):
    leaf = st.one_of(
        st.sampled_from([Number(x) for x in (0.0, 1.0, 2.0, 0.5, -1.0)]),
        st.just(FluentExpr("g")),
        terms(vars_).map(lambda t: FluentExpr("f", (t,))),
    )
    if depth == 0:
        return leaf
    sub = num_exprs(vars_, depth - 1)
    divisor = st.one_of(
        st.sampled_from([Number(2.0), Number(4.0)]),
        st.just(FluentExpr("g")),
        terms(vars_).map(lambda t: FluentExpr("f", (t,))),
    )
    return st.one_of(
        leaf,
        st.tuples(st.sampled_from("+-*"), sub, sub).map(lambda x: BinaryOp(*x)),
        st.tuples(sub, divisor).map(lambda x: BinaryOp("/", x[0], x[1])),
        sub.map(Negate),
    )


def formulas(vars_: tuple[str, ...] = (), depth: int = 3):
    atoms = st.one_of(
        st.just(Atom("r")),
        terms(vars_).map(lambda t: Atom("p", (t,))),
        st.tuples(terms(vars_), terms(vars_)).map(lambda x: Atom("q", x)),
        st.tuples(terms(vars_), terms(vars_)).map(lambda x: Equals(*x)),
        st.tuples(st.sampled_from(["<", "<=", "=", ">=", ">"]), num_exprs(vars_, 1), num_exprs(vars_, 1)).map(
            lambda x: Compare(*x)
        ),
    )
    if depth == 0:
        return atoms
    sub = formulas(vars_, depth - 1)
    var = f"?v{len(vars_)}"
    quant_body = formulas(vars_ + (var,), depth - 1)
    qtype = st.sampled_from(["t", "s"])
    return st.one_of(
        atoms,
        sub.map(Not),
        st.lists(sub, min_size=0, max_size=3).map(lambda xs: And(tuple(xs))),
        st.lists(sub, min_size=0, max_size=3).map(lambda xs: Or(tuple(xs))),
        st.tuples(sub, sub).map(lambda x: Imply(*x)),
        st.tuples(qtype, quant_body).map(lambda x: Exists((Parameter(var, (x[0],)),), x[1])),
        st.tuples(qtype, quant_body).map(lambda x: Forall((Parameter(var, (x[0],)),), x[1])),
    )


ALL_FACTS = [("r",)] + [("p", o) for o in OBJS] + [("q", a, b) for a in OBJS for b in OBJS]
VALUE = st.sampled_from([-2.0, -1.0, 0.0, 0.5, 1.0, 2.0, 4.0])


@st.composite
def states(draw):
    facts = draw(st.sets(st.sampled_from(ALL_FACTS), max_size=12))
    fluents = {}
    for key in [("g",)] + [("f", o) for o in OBJS]:
        if draw(st.integers(0, 9)) > 0:  # mostly defined, sometimes undefined
            fluents[key] = draw(VALUE)
    return facts, fluents


# ---------------------------------------------------------------------------- properties
@SETTINGS
@given(formulas(), states())
def test_random_formula_agrees_with_unified_planning(formula, st_):
    facts, fluents = st_
    state = State(facts, fluents, UNIVERSE)
    ours = compile_condition(formula, (), UNIVERSE).holds(state, ())
    assert ours == up_side().holds(formula, facts, fluents)


@SETTINGS
@given(formulas(depth=2), formulas(depth=2), states())
def test_de_morgan_under_not(a, b, st_):
    state = State(st_[0], st_[1], UNIVERSE)

    def holds(f):
        return compile_condition(f, (), UNIVERSE).holds(state, ())

    assert holds(Not(And((a, b)))) == holds(Or((Not(a), Not(b))))
    assert holds(Not(Or((a, b)))) == holds(And((Not(a), Not(b))))


@SETTINGS
@given(formulas(depth=2), states())
def test_explain_is_none_exactly_when_the_condition_holds(formula, st_):
    state = State(st_[0], st_[1], UNIVERSE)
    cond = compile_condition(formula, (), UNIVERSE)
    why = cond.explain(state, ())
    assert (why is None) == cond.holds(state, ())
    if why is not None:
        assert why.startswith("(")


@SETTINGS
@given(formulas(("?x",), depth=2), st.sampled_from(OBJS), states())
def test_parameters_bind_like_substitution(formula, obj, st_):
    """Compiling with a parameter and passing the object equals evaluating the ground formula."""
    from plansys.semantics.grounding import substitute

    state = State(st_[0], st_[1], UNIVERSE)
    lifted = compile_condition(formula, ("?x",), UNIVERSE).holds(state, (obj,))
    ground = compile_condition(substitute(formula, {"?x": obj}), (), UNIVERSE).holds(state, ())
    assert lifted == ground


def _up_apply_conditional(cond, eff_fact, facts, fluents):
    """UP's sequential simulator on a one-action problem: (when cond (p a)) + (not (p a))."""
    up_ = up_side()
    up = up_.up
    from unified_planning.engines.sequential_simulator import UPSequentialSimulator

    pb = up_.pb.clone()
    act = up.InstantaneousAction("act")
    act.add_effect(up_.p(up_.objs["a"]), up.FALSE())
    act.add_effect(up_.p(up_.objs["a"]), up.TRUE(), up_.formula(cond, {}))
    pb.add_action(act)
    for key in facts:
        fl = {"p": up_.p, "q": up_.q, "r": up_.r}[key[0]]
        pb.set_initial_value(fl(*(up_.objs[a] for a in key[1:])), True)
    for key, v in fluents.items():
        fl = {"f": up_.f, "g": up_.g}[key[0]]
        pb.set_initial_value(fl(*(up_.objs[a] for a in key[1:])), Fraction(v))
    # every fluent needs a value for the simulator's initial state
    for o in OBJS:
        k = up_.f(up_.objs[o])
        if ("f", o) not in fluents:
            pb.set_initial_value(k, 100)
    if ("g",) not in fluents:
        pb.set_initial_value(up_.g(), 100)
    from unified_planning.exceptions import UPTypeError

    try:
        sim = UPSequentialSimulator(pb, error_on_failed_checks=False)
        s1 = sim.apply(sim.get_initial_state(), act)
    except (AssertionError, ZeroDivisionError, UPTypeError):
        # UP 1.3.0's simplifier crashes on a division by a fluent whose value is 0, when
        # building the simulator (static fluents folded to constants) and when applying the
        # action (a quantifier expanded over such a fluent: `assert right.constant_value() != 0`,
        # `integer modulo by zero`): UP gives no answer to compare with. Division by zero is
        # specified in test_semantics_evaluator. Its substituter also rejects expanding
        # `(exists (?v - s) (= a ?v))` when `a` is not of type s (UPTypeError): no answer either.
        assume(False)
    return s1.get_value(up_.p(up_.objs["a"])).bool_constant_value()


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(formulas(depth=2), states())
def test_conditional_effect_with_delete_and_add_matches_up_simulator(cond, st_):
    """(and (not (p a)) (when cond (p a))): the add wins when cond holds (add after delete)."""
    from plansys.pddl.model import AddEffect, ConditionalEffect, DeleteEffect

    facts, fluents = st_
    # the UP simulator needs all numeric fluents defined; mirror that here
    fluents = dict(fluents)
    for key in [("g",)] + [("f", o) for o in OBJS]:
        fluents.setdefault(key, 100.0)
    state = State(facts, fluents, UNIVERSE)
    prog = compile_effects(
        (
            DeleteEffect(Atom("p", (ObjectRef("a"),))),
            ConditionalEffect(cond, (AddEffect(Atom("p", (ObjectRef("a"),))),)),
        ),
        (),
        UNIVERSE,
    )
    prog.changes(state, ()).apply(state)
    assert (("p", "a") in state.facts) == _up_apply_conditional(cond, ("p", "a"), facts, fluents)
