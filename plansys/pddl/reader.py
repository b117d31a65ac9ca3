"""Recursive-descent reader: PDDL 2.1 (+ derived predicates, TILs) text -> model.

Why recursive descent over the lexer's tree: the tree already carries positions, so each
grammar rule is a small function that inspects one list and can point at the exact atom
that is wrong. Deep nesting is safe: ``and``/``or`` chains are flattened iteratively
(``(and (and (and ...)))`` any depth) and every other kind of nesting is limited to
:data:`MAX_NESTING` levels with a clean :class:`~plansys.errors.PDDLSyntaxError`.

Semantic checks (unknown names, arity, argument types for constants/objects, undeclared
variables, duplicates, domain-name mismatch) are done while reading, so every error
carries the line and column of the offending text. A problem is fully checked only when
its domain is given; without one only the grammar is checked.
"""
from __future__ import annotations

import gc
import os
import re
from pathlib import Path
from typing import Iterator

from plansys.errors import ConfigError, PDDLSemanticError, PDDLSyntaxError, PlansysError, SourceLocation
from plansys.pddl.lexer import SAtom, SList, Source, _build, decode, unclosed_error
from plansys.pddl.model import (
    NUMBER,
    OBJECT,
    TRUE,
    ActionDecl,
    AddEffect,
    And,
    Atom,
    BinaryOp,
    Compare,
    ConditionalEffect,
    DeleteEffect,
    DerivedDecl,
    Domain,
    DurationConstraint,
    DurationRef,
    DurativeActionDecl,
    Effect,
    Equals,
    Exists,
    FluentExpr,
    Forall,
    ForallEffect,
    Formula,
    FunctionDecl,
    GroundAtom,
    Imply,
    Metric,
    Negate,
    Not,
    NumericEffect,
    NumExpr,
    Number,
    ObjectDecl,
    ObjectRef,
    Or,
    Parameter,
    PredicateDecl,
    Problem,
    Term,
    TimedLiteral,
    TimeRef,
    TypeDecl,
    Variable,
)
from plansys.pddl.types import TypeHierarchy

__all__ = [
    "parse_domain",
    "parse_problem",
    "read_domain",
    "read_problem",
    "REQUIREMENTS",
    "MAX_NESTING",
    "MAX_FILE_BYTES",
]

#: Every requirement flag of PDDL 1.2, 2.1, 2.2, 3.0 and 3.1.
REQUIREMENTS = frozenset(
    """
    :strips :typing :negative-preconditions :disjunctive-preconditions :equality
    :existential-preconditions :universal-preconditions :quantified-preconditions
    :conditional-effects :adl :fluents :numeric-fluents :object-fluents
    :durative-actions :duration-inequalities :continuous-effects
    :derived-predicates :timed-initial-literals :preferences :constraints
    :action-costs :domain-axioms :subgoals-through-axioms :safety-constraints
    :expression-evaluation :open-world :true-negation :ucpop :time
    :timed-effects :non-deterministic
    """.split()
)
#: Deepest nesting of formulas / expressions other than flattened and/or chains.
MAX_NESTING = 200
#: Larger files are rejected before reading (a 10 MB domain is read in about a second).
MAX_FILE_BYTES = 64 * 1024 * 1024

_NUM_RE = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?\Z")
_NAME_RE = re.compile(r"[^\W\d][\w\-]*\Z")
_COMPARE_OPS = frozenset(("<", "<=", "=", ">=", ">"))
_ARITH_OPS = frozenset(("+", "-", "*", "/"))
_NUM_EFFECT_OPS = frozenset(("assign", "increase", "decrease", "scale-up", "scale-down"))
_DOMAIN_SECTIONS = (
    ":requirements", ":types", ":constants", ":predicates", ":functions",
    ":action", ":durative-action", ":derived",
)
_PROBLEM_SECTIONS = (":domain", ":requirements", ":objects", ":init", ":goal", ":metric")
_ALL_SECTIONS = frozenset(_DOMAIN_SECTIONS + _PROBLEM_SECTIONS)
_UNSUPPORTED_SECTIONS = frozenset((":constraints", ":extends", ":timeless", ":safety", ":length", ":situation"))
_FLIP = {"<": ">", "<=": ">=", "=": "=", ">=": "<=", ">": "<"}


def _close(word: str, choices, n: int = 1) -> list[str]:
    """'Did you mean' candidates; difflib is imported only when there is an error."""
    import difflib

    return difflib.get_close_matches(word, sorted(choices), n=n)


# ---------------------------------------------------------------------------
# Public API
# ---------------------------------------------------------------------------
def parse_domain(text: str, file: str | None = None) -> Domain:
    """Parse a domain from ``text``; ``file`` is used only in error locations."""
    return _run(text, file, lambda r, root: r.domain(root))


def parse_problem(text: str, file: str | None = None, domain: Domain | None = None) -> Problem:
    """Parse a problem; with ``domain`` every name, arity and argument type is checked
    and the problem's ``(:domain ...)`` must name that domain."""
    return _run(text, file, lambda r, root: r.problem(root, domain))


def read_domain(path: str | os.PathLike) -> Domain:
    """Read a domain file (the file name appears in every error)."""
    name, text = _read_file(path)
    return parse_domain(text, name)


def read_problem(path: str | os.PathLike, domain: Domain | None = None) -> Problem:
    """Read a problem file, checked against ``domain`` when given."""
    name, text = _read_file(path)
    return parse_problem(text, name, domain)


def _read_file(path: str | os.PathLike) -> tuple[str, str]:
    name = os.fspath(path)
    p = Path(name)
    try:
        size = p.stat().st_size
        if size > MAX_FILE_BYTES:
            raise PDDLSyntaxError(
                f"file is {size / 1e6:.1f} MB; the reader accepts at most {MAX_FILE_BYTES // (1024 * 1024)} MB",
                SourceLocation(name, 1, 1),
            )
        data = p.read_bytes()
    except OSError as exc:
        raise ConfigError(f"cannot read PDDL file '{name}': {exc.strerror or exc}") from None
    return name, decode(data, name)


def _run(text: str, file: str | None, body):
    if isinstance(text, bytes):
        text = decode(text, file)
    # Reading allocates many small objects and no cycles: pausing the cyclic GC makes
    # big files (10 MB) about 30 % faster and changes nothing else.
    paused = gc.isenabled()
    gc.disable()
    try:
        return _run_unpaused(text, file, body)
    finally:
        if paused:
            gc.enable()


def _run_unpaused(text: str, file: str | None, body):
    top, unclosed, src = _build(text, file, single=True)
    reader = _Reader(src)
    root = reader.root(top)
    # Unclosed lists were closed implicitly at the end of the text: an error found while
    # reading that tree points nearer the cause (e.g. one action swallowing the next)
    # than "never closed" would, so it wins (with the imbalance added as a note);
    # otherwise report the imbalance alone.
    try:
        result = body(reader, root)
    except PlansysError as err:
        if not unclosed:
            raise
        last = unclosed[-1]
        head = f" '({last[0].raw}'" if last and isinstance(last[0], SAtom) else ""
        note = f"; note that the list{head} opened at line {last.line}, column {last.column} is never closed"
        raise type(err)(err.message + note, err.location) from None
    if unclosed:
        raise unclosed_error(unclosed)
    return result


# ---------------------------------------------------------------------------
# The reader
# ---------------------------------------------------------------------------
class _Reader:
    """One reading pass over one source text; holds the names visible to checks."""

    def __init__(self, src: Source) -> None:
        self.src = src
        self.spelling: dict[str, str] = {}
        # What checks can see; None means "do not check" (problem without domain).
        self.preds: dict[str, PredicateDecl] | None = None
        self.funcs: dict[str, FunctionDecl] | None = None
        self.objs: dict[str, str] | None = None  # object / constant name -> type
        self.th: TypeHierarchy | None = None
        self.in_domain = True
        self._type_ok: set[tuple[str, tuple[str, ...]]] = set()  # (object type, param types) seen fine

    # ------------------------------------------------------------- utilities
    def _syntax(self, node, msg: str) -> PDDLSyntaxError:
        return PDDLSyntaxError(msg, node.loc if node is not None else SourceLocation(self.src.file, 1, 1))

    def _semantic(self, node, msg: str) -> PDDLSemanticError:
        return PDDLSemanticError(msg, node.loc if node is not None else None)

    def _spell(self, atom: SAtom) -> str:
        self.spelling.setdefault(atom.text, atom.raw)
        return atom.text

    def name(self, node, what: str) -> str:
        if not isinstance(node, SAtom):
            raise self._syntax(node, f"expected {what} but found a parenthesised list")
        if not _NAME_RE.match(node.text):
            raise self._syntax(node, f"'{node.raw}' is not a valid name for {what}")
        return self._spell(node)

    def head(self, node: SList, what: str) -> str:
        if not node:
            raise self._syntax(node, f"empty list '()' where {what} was expected")
        h = node[0]
        if not isinstance(h, SAtom):
            raise self._syntax(h, f"expected {what} but found a list in first position")
        return h.text

    def _depth(self, node, depth: int) -> None:
        if depth > MAX_NESTING:
            raise self._syntax(node, f"nesting too deep (max {MAX_NESTING} levels)")

    def _flatten(self, node: SList, op: str) -> Iterator:
        """Children of an ``op`` list with nested ``op`` lists spliced in (iteratively)."""
        stack = [iter(node[1:])]
        while stack:
            for child in stack[-1]:
                if isinstance(child, SList) and child and isinstance(child[0], SAtom) and child[0].text == op:
                    stack.append(iter(child[1:]))
                    break
                yield child
            else:
                stack.pop()

    def root(self, top: list) -> SList:
        if not top:
            raise PDDLSyntaxError(
                "the input is empty: expected '(define (domain NAME) ...)' or '(define (problem NAME) ...)'",
                SourceLocation(self.src.file, 1, 1),
            )
        first = top[0]
        if not isinstance(first, SList) or not first or not isinstance(first[0], SAtom) or first[0].text != "define":
            raise self._syntax(first, "missing '(define': a PDDL file must start with '(define (domain NAME) ...)' or '(define (problem NAME) ...)'")
        if len(top) > 1:
            raise self._syntax(top[1], "unexpected text after the end of '(define ...)'")
        return first

    def _header(self, root: SList, kind: str) -> tuple[SAtom, str]:
        if len(root) < 2 or not isinstance(root[1], SList) or not root[1]:
            raise self._syntax(root[1] if len(root) > 1 else root, f"expected '({kind} NAME)' after 'define'")
        hdr = root[1]
        h = self.head(hdr, f"'({kind} NAME)'")
        if h != kind:
            other = "problem" if kind == "domain" else "domain"
            if h == other:
                raise self._syntax(hdr, f"this is a {other} definition, but a {kind} was expected")
            raise self._syntax(hdr[0], f"expected '({kind} NAME)' after 'define', found '({hdr[0].raw}'")
        if len(hdr) != 2:
            raise self._syntax(hdr, f"'({kind} NAME)' takes exactly one name")
        return hdr[1], self.name(hdr[1], f"the {kind} name")

    def _sections(self, root: SList, known: tuple[str, ...]) -> list[tuple[str, SList]]:
        out = []
        for sec in root[2:]:
            if not isinstance(sec, SList):
                raise self._syntax(sec, f"unexpected '{sec.raw}': expected a section such as '({known[0]} ...)'")
            key = self.head(sec, "a section keyword")
            if key in _UNSUPPORTED_SECTIONS:
                raise self._syntax(sec[0], f"section '{sec[0].raw}' is valid PDDL but not supported by plansys")
            if key not in known:
                close = _close(key, known, n=1)
                hint = f" (did you mean '{close[0]}'?)" if close else ""
                raise self._syntax(sec[0], f"unknown section keyword '{sec[0].raw}'{hint}")
            self._check_not_swallowing(sec)
            out.append((key, sec))
        return out

    def _check_not_swallowing(self, sec: SList) -> None:
        """A section list containing another section means a ')' is missing before it.

        Why here: an unclosed action silently absorbs the following sections, and the
        grammar error that follows would point somewhere confusing. The location given is
        where the ')' is missing: just after the last element before the nested section.
        """
        for i in range(1, len(sec)):
            k = sec[i]
            if isinstance(k, SList) and k and isinstance(k[0], SAtom) and k[0].text in _ALL_SECTIONS:
                nested = k[0].raw + (f" {k[1].raw}" if len(k) > 1 and isinstance(k[1], SAtom) else "")
                title = sec[0].raw + (f" {sec[1].raw}" if len(sec) > 1 and isinstance(sec[1], SAtom) else "")
                prev = sec[i - 1]
                if isinstance(prev, SList) and prev.end >= 0:
                    loc = self.src.loc(prev.end + 1)
                elif isinstance(prev, SAtom):
                    loc = self.src.loc(prev.pos + len(prev.text))
                else:
                    loc = k.loc
                raise PDDLSyntaxError(
                    f"'({title}' opened at line {sec.line} is not closed: a ')' is probably missing here,"
                    f" before '({nested}' at line {k.line}",
                    loc,
                )

    # ------------------------------------------------------------- typed lists
    def typed_list(self, items, variables: bool, what: str, allow_either: bool = True) -> list[tuple[SAtom, tuple[str, ...], SAtom | SList | None]]:
        """``a b - t c - (either u v) d`` -> [(atom, types, type_node)]; untyped -> object."""
        out: list = []
        pending: list[SAtom] = []
        i, n = 0, len(items)
        while i < n:
            it = items[i]
            if isinstance(it, SAtom) and it.text == "-":
                if not pending:
                    raise self._syntax(it, f"'-' must follow at least one {what}")
                if i + 1 >= n:
                    raise self._syntax(it, "missing type name after '-'")
                tnode = items[i + 1]
                types = self.type_ref(tnode, allow_either)
                out.extend((p, types, tnode) for p in pending)
                pending = []
                i += 2
                continue
            if not isinstance(it, SAtom):
                raise self._syntax(it, f"expected a {what} but found a parenthesised list")
            if variables:
                if not it.text.startswith("?") or not _NAME_RE.match(it.text[1:]):
                    raise self._syntax(it, f"expected a variable such as '?x' but found '{it.raw}'")
            else:
                self.name(it, f"a {what}")
            pending.append(it)
            i += 1
        out.extend((p, (OBJECT,), None) for p in pending)
        return out

    def type_ref(self, node, allow_either: bool = True) -> tuple[str, ...]:
        if isinstance(node, SAtom):
            return (self.name(node, "a type"),)
        if allow_either and node and isinstance(node[0], SAtom) and node[0].text == "either" and len(node) > 1:
            return tuple(self.name(t, "a type") for t in node[1:])
        raise self._syntax(node, "expected a type name or '(either TYPE ...)'")

    def check_types(self, types: tuple[str, ...], node) -> None:
        if self.th is None:
            return
        for t in types:
            if t not in self.th:
                bad = node
                if isinstance(node, SList):
                    bad = next((a for a in node[1:] if isinstance(a, SAtom) and a.text == t), node)
                raise self._semantic(bad, f"unknown type '{t}'")

    def params(self, node, what: str = "parameter") -> tuple[Parameter, ...]:
        """A parenthesised variable list ``(?a ?b - t ?c)``."""
        if not isinstance(node, SList):
            raise self._syntax(node, f"expected a parenthesised {what} list such as '(?x - type)'")
        return self.param_items(node, what)

    def param_items(self, node: list, what: str = "parameter") -> tuple[Parameter, ...]:
        seen: dict[str, SAtom] = {}
        out = []
        for atom, types, tnode in self.typed_list(node, True, what):
            if atom.text in seen:
                raise self._semantic(atom, f"variable '{atom.raw}' is declared twice in the same list")
            seen[atom.text] = atom
            self.check_types(types, tnode)
            out.append(Parameter(atom.text, types))
        return tuple(out)

    # ------------------------------------------------------------- terms
    def term(self, node, scope: dict) -> Term:
        if not isinstance(node, SAtom):
            raise self._syntax(node, "expected a variable or an object name but found a parenthesised list")
        t = node.text
        if t[0] == "?":
            if t not in scope:
                raise self._semantic(node, f"undeclared variable '{node.raw}'")
            return Variable(t)
        objs = self.objs
        if objs is not None and t in objs:
            return ObjectRef(t)  # fast path: declared names were validated already
        self.name(node, "an object")
        if self.objs is not None and t not in self.objs:
            if self.in_domain:
                raise self._semantic(node, f"unknown constant '{node.raw}' (not declared in :constants)")
            raise self._semantic(node, f"unknown object '{node.raw}'")
        return ObjectRef(t)

    def args_for(self, node: SList, decl, kind: str, scope: dict) -> tuple[Term, ...]:
        """The arguments of a predicate/function application, checked against ``decl``."""
        args = tuple(self.term(a, scope) for a in node[1:])
        if decl is None:
            return args
        if len(args) != len(decl.params):
            raise self._semantic(
                node,
                f"{kind} '{node[0].raw}' takes {len(decl.params)} argument{'s' if len(decl.params) != 1 else ''}"
                f" but {len(args)} {'are' if len(args) != 1 else 'is'} given",
            )
        if self.th is not None and self.objs is not None:
            ok = self._type_ok
            for i, (a, p) in enumerate(zip(args, decl.params)):
                if isinstance(a, ObjectRef):
                    have = self.objs[a.name]
                    key = (have, p.types)
                    if key in ok:
                        continue
                    if self.th.matches(have, p.types):
                        ok.add(key)
                    else:
                        want = p.types[0] if len(p.types) == 1 else "(either " + " ".join(p.types) + ")"
                        raise self._semantic(
                            node[i + 1],
                            f"argument '{node[i + 1].raw}' of {kind} '{node[0].raw}' has type '{have}'"
                            f" but parameter {i + 1} ({p.name}) expects '{want}'",
                        )
        return args

    def atom(self, node: SList, scope: dict) -> Atom:
        name = self.head(node, "a predicate name")
        decl = None
        if self.preds is not None:
            decl = self.preds.get(name)
            if decl is None:
                raise self._semantic(node[0], f"undeclared predicate '{node[0].raw}'")
        else:
            self.name(node[0], "a predicate")
        return Atom(name, self.args_for(node, decl, "predicate", scope))

    # ------------------------------------------------------------- numbers
    def num(self, node, scope: dict, depth: int, dur: bool = False, metric: bool = False) -> NumExpr:
        self._depth(node, depth)
        if isinstance(node, SAtom):
            t = node.text
            if _NUM_RE.match(t):
                return Number(float(t))
            if t == "?duration" and dur:
                return DurationRef()
            if t == "#t" and dur:
                return TimeRef()
            if t == "total-time" and metric:
                return FluentExpr("total-time")
            if t[0] == "?":
                if t == "?duration":
                    raise self._semantic(node, "'?duration' is only allowed inside a durative action")
                raise self._syntax(node, f"expected a numeric expression but found the variable '{node.raw}'")
            raise self._syntax(node, f"expected a number or a function application such as '(f ...)' but found '{node.raw}'")
        h = self.head(node, "a numeric expression")
        if h in _ARITH_OPS:
            if len(node) < 2:
                raise self._syntax(node, f"'({h})' needs at least one argument")
            vals = [self.num(a, scope, depth + 1, dur, metric) for a in node[1:]]
            if len(vals) == 1:
                if h == "-":
                    return Negate(vals[0])
                if h in ("+", "*"):
                    return vals[0]
                raise self._syntax(node, "'(/ ...)' needs two arguments")
            acc = vals[0]
            for v in vals[1:]:
                acc = BinaryOp(h, acc, v)
            return acc
        if h == "total-time" and metric:
            if len(node) != 1:
                raise self._syntax(node, "'(total-time)' takes no arguments")
            return FluentExpr("total-time")
        return self.fluent(node, scope)

    def fluent(self, node, scope: dict) -> FluentExpr:
        if not isinstance(node, SList):
            raise self._syntax(node, f"expected a function application such as '(f ...)' but found '{node.raw}'")
        name = self.head(node, "a function name")
        decl = None
        if self.funcs is not None:
            decl = self.funcs.get(name)
            if decl is None:
                if self.preds is not None and name in self.preds:
                    raise self._semantic(node[0], f"'{node[0].raw}' is a predicate, not a function")
                raise self._semantic(node[0], f"undeclared function '{node[0].raw}'")
        self.name(node[0], "a function")
        return FluentExpr(name, self.args_for(node, decl, "function", scope))

    @staticmethod
    def _numeric_arg(node) -> bool:
        if isinstance(node, SList):
            return True
        t = node.text
        return t == "?duration" or t == "#t" or bool(_NUM_RE.match(t))

    # ------------------------------------------------------------- formulas
    def formula(self, node, scope: dict, depth: int = 0, dur: bool = False) -> Formula:
        self._depth(node, depth)
        if not isinstance(node, SList):
            raise self._syntax(node, f"expected a formula in parentheses but found '{node.raw}'")
        h = self.head(node, "a formula")
        n = len(node)
        if h == "and" or h == "or":
            args = tuple(self.formula(c, scope, depth + 1, dur) for c in self._flatten(node, h))
            return And(args) if h == "and" else Or(args)
        if h == "not":
            if n != 2:
                raise self._syntax(node, "'(not ...)' takes exactly one formula")
            return Not(self.formula(node[1], scope, depth + 1, dur))
        if h == "imply":
            if n != 3:
                raise self._syntax(node, "'(imply A B)' takes exactly two formulas")
            return Imply(self.formula(node[1], scope, depth + 1, dur), self.formula(node[2], scope, depth + 1, dur))
        if h == "exists" or h == "forall":
            if n != 3:
                raise self._syntax(node, f"'({h} (?x - type) FORMULA)' takes a variable list and one formula")
            ps = self.params(node[1], what="quantified variable")
            inner = dict(scope)
            inner.update((p.name, p.types) for p in ps)
            body = self.formula(node[2], inner, depth + 1, dur)
            return Exists(ps, body) if h == "exists" else Forall(ps, body)
        if h in _COMPARE_OPS:
            if n != 3:
                raise self._syntax(node, f"'({h} A B)' takes exactly two arguments")
            a, b = node[1], node[2]
            if h == "=" and not self._numeric_arg(a) and not self._numeric_arg(b):
                return Equals(self.term(a, scope), self.term(b, scope))
            return Compare(h, self.num(a, scope, depth + 1, dur), self.num(b, scope, depth + 1, dur))
        if self._is_timed(node, ("at", "over")):
            raise self._syntax(node, f"'({h} {node[1].raw} ...)' is only allowed in a durative action's :condition or :effect")
        if h in ("when", "assign", "increase", "decrease", "scale-up", "scale-down"):
            raise self._syntax(node, f"'({h} ...)' is an effect, not a condition")
        return self.atom(node, scope)

    def _is_timed(self, node: SList, heads: tuple[str, ...]) -> bool:
        if len(node) != 3 or not isinstance(node[1], SAtom) or not isinstance(node[0], SAtom):
            return False
        h = node[0].text
        if h not in heads:
            return False
        if not isinstance(node[2], SList):
            return False  # e.g. the predicate (at start-pos loc) of a logistics domain
        spec = node[1].text
        return (h == "at" and spec in ("start", "end")) or (h == "over" and spec == "all")

    def _timed(self, node) -> tuple[str, object] | None:
        """``(at start X)`` -> ("start", X), ``(over all X)`` -> ("all", X), ``(at end X)``."""
        if isinstance(node, SList) and self._is_timed(node, ("at", "over")):
            return node[1].text, node[2]
        return None

    def timed_condition(self, node, scope: dict) -> tuple[Formula, Formula, Formula]:
        parts: dict[str, list[Formula]] = {"start": [], "all": [], "end": []}
        if isinstance(node, SList) and len(node) == 0:
            return TRUE, TRUE, TRUE
        items = self._flatten(node, "and") if self._is_and(node) else iter((node,))
        for item in items:
            tc = self._timed(item)
            if tc is None:
                raise self._syntax(item, "a durative action's condition must be wrapped in '(at start ...)', '(over all ...)' or '(at end ...)'")
            when, body = tc
            f = self.formula(body, scope, 1, dur=True)
            if isinstance(f, And):
                parts[when].extend(f.args)
            else:
                parts[when].append(f)
        return tuple(self._conj(parts[k]) for k in ("start", "all", "end"))  # type: ignore[return-value]

    @staticmethod
    def _is_and(node) -> bool:
        return isinstance(node, SList) and bool(node) and isinstance(node[0], SAtom) and node[0].text == "and"

    @staticmethod
    def _conj(items: list[Formula]) -> Formula:
        return items[0] if len(items) == 1 else And(tuple(items))

    # ------------------------------------------------------------- effects
    def effects(self, node, scope: dict, depth: int = 0, dur: bool = False) -> list[Effect]:
        self._depth(node, depth)
        if not isinstance(node, SList):
            raise self._syntax(node, f"expected an effect in parentheses but found '{node.raw}'")
        if not node:
            return []
        h = self.head(node, "an effect")
        if h == "and":
            out: list[Effect] = []
            for c in self._flatten(node, "and"):
                out.extend(self.effects(c, scope, depth + 1, dur))
            return out
        if h == "not":
            if len(node) != 2 or not isinstance(node[1], SList):
                raise self._syntax(node, "'(not ...)' in an effect takes exactly one atom")
            inner = node[1]
            if inner and isinstance(inner[0], SAtom) and inner[0].text in ("=", "and", "not", "or"):
                raise self._syntax(inner, f"'(not ({inner[0].raw} ...))' is not a valid effect; only an atom can be deleted")
            return [DeleteEffect(self.atom(inner, scope))]
        if h in _NUM_EFFECT_OPS:
            if len(node) != 3:
                raise self._syntax(node, f"'({h} (f ...) VALUE)' takes a function and a value")
            return [NumericEffect(h, self.fluent(node[1], scope), self.num(node[2], scope, depth + 1, dur))]
        if h == "when":
            if len(node) != 3:
                raise self._syntax(node, "'(when CONDITION EFFECT)' takes a condition and an effect")
            cond = self.formula(node[1], scope, depth + 1, dur)
            return [ConditionalEffect(cond, tuple(self.effects(node[2], scope, depth + 1, dur)))]
        if h == "forall":
            if len(node) != 3:
                raise self._syntax(node, "'(forall (?x - type) EFFECT)' takes a variable list and an effect")
            ps = self.params(node[1], what="quantified variable")
            inner = dict(scope)
            inner.update((p.name, p.types) for p in ps)
            return [ForallEffect(ps, tuple(self.effects(node[2], inner, depth + 1, dur)))]
        if self._is_timed(node, ("at", "over")):
            raise self._syntax(node, f"'({h} {node[1].raw} ...)' is only allowed in a durative action")
        if h in _COMPARE_OPS or h in ("or", "exists", "imply"):
            raise self._syntax(node, f"'({h} ...)' is a condition, not an effect")
        return [AddEffect(self.atom(node, scope))]

    def timed_effects(self, node, scope: dict, depth: int = 0) -> tuple[list[Effect], list[Effect]]:
        self._depth(node, depth)
        start: list[Effect] = []
        end: list[Effect] = []
        if isinstance(node, SList) and len(node) == 0:
            return start, end
        items = self._flatten(node, "and") if self._is_and(node) else iter((node,))
        for item in items:
            tc = self._timed(item)
            if tc is not None:
                when, body = tc
                if when == "all":
                    raise self._syntax(item, "'(over all ...)' is not allowed in an effect (continuous effects are not supported)")
                (start if when == "start" else end).extend(self.effects(body, scope, depth + 1, dur=True))
                continue
            h = self.head(item, "an effect") if isinstance(item, SList) else ""
            if h == "forall" and len(item) == 3:
                ps = self.params(item[1], what="quantified variable")
                inner = dict(scope)
                inner.update((p.name, p.types) for p in ps)
                s, e = self.timed_effects(item[2], inner, depth + 1)
                if s:
                    start.append(ForallEffect(ps, tuple(s)))
                if e:
                    end.append(ForallEffect(ps, tuple(e)))
                continue
            if h == "when" and len(item) == 3:
                cond_time, cond = self._when_condition(item[1], scope, depth)
                s, e = self.timed_effects(item[2], scope, depth + 1)
                if s:
                    start.append(ConditionalEffect(cond, tuple(s), None if cond_time == "start" else cond_time))
                if e:
                    end.append(ConditionalEffect(cond, tuple(e), None if cond_time == "end" else cond_time))
                continue
            raise self._syntax(item if isinstance(item, SList) else node, "an effect of a durative action must be wrapped in '(at start ...)' or '(at end ...)'")
        return start, end

    def _when_condition(self, node, scope: dict, depth: int) -> tuple[str, Formula]:
        parts: dict[str, list[Formula]] = {"start": [], "all": [], "end": []}
        items = self._flatten(node, "and") if self._is_and(node) else iter((node,))
        for item in items:
            tc = self._timed(item)
            if tc is None:
                raise self._syntax(item, "the condition of a durative '(when ...)' must be wrapped in '(at start ...)' or '(at end ...)'")
            f = self.formula(tc[1], scope, depth + 2, dur=True)
            parts[tc[0]].extend(f.args if isinstance(f, And) else (f,))
        used = [k for k in parts if parts[k]]
        if parts["all"] or len(used) > 1:
            raise self._syntax(node, "a durative '(when ...)' condition must be at one time point ('at start' or 'at end')")
        if not used:
            return "start", TRUE
        return used[0], self._conj(parts[used[0]])

    # ------------------------------------------------------------- domain
    def domain(self, root: SList) -> Domain:
        _, dname = self._header(root, "domain")
        sections = self._sections(root, _DOMAIN_SECTIONS)
        by_kind: dict[str, list[SList]] = {}
        for key, sec in sections:
            by_kind.setdefault(key, []).append(sec)

        reqs = self.requirements(by_kind.get(":requirements", ()))
        types = self.types_section(by_kind.get(":types", ()))
        self.th = TypeHierarchy(types)
        constants: dict[str, ObjectDecl] = {}
        for sec in by_kind.get(":constants", ()):
            self.object_list(sec, constants, "constant")
        self.objs = {k: v.type for k, v in constants.items()}

        predicates: dict[str, PredicateDecl] = {}
        for sec in by_kind.get(":predicates", ()):
            for p in sec[1:]:
                if not isinstance(p, SList):
                    raise self._syntax(p, f"expected a predicate declaration such as '(name ?x - type)' but found '{p.raw}'")
                name = self.head(p, "a predicate name")
                self.name(p[0], "a predicate")
                if name in predicates:
                    first = predicates[name].loc
                    raise self._semantic(p[0], f"predicate '{p[0].raw}' is declared twice (first at line {first.line})")
                predicates[name] = PredicateDecl(name, self.param_items(p[1:]), p.loc)
        self.preds = predicates

        functions: dict[str, FunctionDecl] = {}
        for sec in by_kind.get(":functions", ()):
            self.function_section(sec, functions)
        self.funcs = functions

        actions: dict[str, ActionDecl] = {}
        durative: dict[str, DurativeActionDecl] = {}
        derived: dict[str, list[DerivedDecl]] = {}
        for key, sec in sections:
            if key == ":action" or key == ":durative-action":
                if len(sec) < 2:
                    raise self._syntax(sec, f"'({key})' needs a name")
                aname = self.name(sec[1], "an action name")
                prev = actions.get(aname) or durative.get(aname)
                if prev is not None:
                    raise self._semantic(sec[1], f"action '{sec[1].raw}' is declared twice (first at line {prev.loc.line})")
                if key == ":action":
                    actions[aname] = self.action(sec, aname)
                else:
                    durative[aname] = self.durative_action(sec, aname)
            elif key == ":derived":
                d = self.derived_rule(sec)
                derived.setdefault(d.predicate.name, []).append(d)

        return Domain(
            name=dname,
            requirements=reqs,
            types=types,
            constants=constants,
            predicates=predicates,
            functions=functions,
            actions=actions,
            durative_actions=durative,
            derived={k: tuple(v) for k, v in derived.items()},
            spelling=self.spelling,
            source=self.src.file,
        )

    def requirements(self, secs) -> tuple[str, ...]:
        out: list[str] = []
        for sec in secs:
            for r in sec[1:]:
                if not isinstance(r, SAtom):
                    raise self._syntax(r, "expected a requirement such as ':strips' but found a list")
                if r.text not in REQUIREMENTS:
                    close = _close(r.text, REQUIREMENTS, n=1)
                    hint = f" (did you mean '{close[0]}'?)" if close else ""
                    raise self._syntax(r, f"unknown requirement '{r.raw}'{hint}")
                if r.text not in out:
                    out.append(r.text)
        return tuple(out)

    def types_section(self, secs) -> dict[str, TypeDecl]:
        types: dict[str, TypeDecl] = {}
        implicit: dict[str, SAtom] = {}
        for sec in secs:
            for atom, parents, tnode in self.typed_list(sec[1:], False, "type name", allow_either=False):
                name = atom.text
                parent = parents[0]
                if name == OBJECT:
                    if parent != OBJECT:
                        raise self._semantic(atom, "the type 'object' cannot have a parent")
                    continue
                if name == NUMBER:
                    raise self._semantic(atom, "'number' is reserved for numeric functions and cannot be a type")
                prev = types.get(name)
                if prev is not None and name not in implicit:
                    if prev.parent != parent:
                        raise self._semantic(atom, f"type '{atom.raw}' is declared with parent '{parent}' but was declared with parent '{prev.parent}' at line {prev.loc.line}")
                    continue
                implicit.pop(name, None)
                types[name] = TypeDecl(name, parent, atom.loc)
                if parent != OBJECT and parent not in types:
                    # A parent only named after '-' is a top-level type (usual PDDL reading).
                    types[parent] = TypeDecl(parent, OBJECT, tnode.loc)
                    implicit[parent] = tnode
        return types

    def object_list(self, sec: SList, into: dict[str, ObjectDecl], what: str, constants: dict[str, ObjectDecl] | None = None) -> None:
        checked: set[tuple[str, ...]] = set()
        for atom, types, tnode in self.typed_list(sec[1:], False, what, allow_either=False):
            if types not in checked:
                self.check_types(types, tnode)
                checked.add(types)
            name, typ = atom.text, types[0]
            prev = into.get(name) or (constants.get(name) if constants else None)
            if prev is not None:
                kind = "constant" if constants and name in constants else what
                if prev.type != typ:
                    raise self._semantic(atom, f"{what} '{atom.raw}' is declared as '{typ}' but was declared as '{prev.type}' ({kind}) at line {prev.loc.line if prev.loc else '?'}")
                if constants and name in constants:
                    continue  # a domain constant repeated in :objects: same object
                raise self._semantic(atom, f"{what} '{atom.raw}' is declared twice (first at line {prev.loc.line})")
            into[name] = ObjectDecl(name, typ, atom.loc)

    def function_section(self, sec: SList, functions: dict[str, FunctionDecl]) -> None:
        items = sec[1:]
        pending: list[SList] = []
        i, n = 0, len(items)

        def flush(ftype: str) -> None:
            for f in pending:
                name = self.head(f, "a function name")
                self.name(f[0], "a function")
                if name in functions:
                    raise self._semantic(f[0], f"function '{f[0].raw}' is declared twice (first at line {functions[name].loc.line})")
                functions[name] = FunctionDecl(name, self.param_items(f[1:]), ftype, f.loc)
            pending.clear()

        while i < n:
            it = items[i]
            if isinstance(it, SAtom) and it.text == "-":
                if not pending or i + 1 >= n:
                    raise self._syntax(it, "'-' in :functions must follow a function and precede its type ('- number')")
                t = self.type_ref(items[i + 1], allow_either=False)[0]
                if t != NUMBER:
                    if self.th is None or t not in self.th:
                        raise self._semantic(items[i + 1], f"unknown type '{items[i + 1].raw}'")
                flush(t)
                i += 2
                continue
            if not isinstance(it, SList):
                raise self._syntax(it, f"expected a function declaration such as '(name ?x - type)' but found '{it.raw}'")
            pending.append(it)
            i += 1
        flush(NUMBER)

    def _keyed(self, sec: SList, allowed: tuple[str, ...], what: str) -> dict[str, object]:
        """``:key value`` pairs after an action's name."""
        out: dict[str, object] = {}
        items = sec[2:]
        i = 0
        while i < len(items):
            k = items[i]
            if not isinstance(k, SAtom) or not k.text.startswith(":"):
                raise self._syntax(k, f"expected one of {', '.join(allowed)} in {what} '{sec[1].raw}'")
            if k.text not in allowed:
                close = _close(k.text, allowed, n=1)
                hint = f" (did you mean '{close[0]}'?)" if close else ""
                raise self._syntax(k, f"unknown keyword '{k.raw}' in {what} '{sec[1].raw}'{hint}")
            if k.text in out:
                raise self._syntax(k, f"'{k.raw}' appears twice in {what} '{sec[1].raw}'")
            if i + 1 >= len(items) or (isinstance(items[i + 1], SAtom) and items[i + 1].text.startswith(":")):
                raise self._syntax(k, f"'{k.raw}' in {what} '{sec[1].raw}' has no value")
            out[k.text] = items[i + 1]
            i += 2
        return out

    def action(self, sec: SList, name: str) -> ActionDecl:
        kv = self._keyed(sec, (":parameters", ":precondition", ":effect"), "action")
        ps = self.params(kv[":parameters"]) if ":parameters" in kv else ()
        scope = {p.name: p.types for p in ps}
        pre = kv.get(":precondition")
        precondition = TRUE if pre is None or (isinstance(pre, SList) and not pre) else self.formula(pre, scope)
        eff = kv.get(":effect")
        effects = tuple(self.effects(eff, scope)) if eff is not None else ()
        return ActionDecl(name, ps, precondition, effects, sec.loc)

    def durative_action(self, sec: SList, name: str) -> DurativeActionDecl:
        kv = self._keyed(sec, (":parameters", ":duration", ":condition", ":effect"), "durative action")
        ps = self.params(kv[":parameters"]) if ":parameters" in kv else ()
        scope = {p.name: p.types for p in ps}
        duration = self.duration(kv[":duration"], scope) if ":duration" in kv else ()
        cs, co, ce = self.timed_condition(kv[":condition"], scope) if ":condition" in kv else (TRUE, TRUE, TRUE)
        es, ee = self.timed_effects(kv[":effect"], scope) if ":effect" in kv else ([], [])
        return DurativeActionDecl(name, ps, duration, cs, co, ce, tuple(es), tuple(ee), sec.loc)

    def duration(self, node, scope: dict) -> tuple[DurationConstraint, ...]:
        if not isinstance(node, SList):
            raise self._syntax(node, "expected a duration constraint such as '(= ?duration 5)'")
        if not node:
            return ()
        items = self._flatten(node, "and") if self._is_and(node) else iter((node,))
        out = []
        for item in items:
            time = None
            tc = self._timed(item)
            if tc is not None:
                if tc[0] == "all":
                    raise self._syntax(item, "a duration constraint can be '(at start ...)' or '(at end ...)', not '(over all ...)'")
                time, item = tc
            if not isinstance(item, SList) or len(item) != 3 or not isinstance(item[0], SAtom) or item[0].text not in _COMPARE_OPS:
                raise self._syntax(item, "expected a duration constraint such as '(= ?duration 5)' or '(<= ?duration (f ?x))'")
            op, a, b = item[0].text, item[1], item[2]
            if isinstance(b, SAtom) and b.text == "?duration" and not (isinstance(a, SAtom) and a.text == "?duration"):
                op, a, b = _FLIP[op], b, a
            if not (isinstance(a, SAtom) and a.text == "?duration"):
                raise self._syntax(item, "a duration constraint must compare '?duration' with a value")
            out.append(DurationConstraint(op, self.num(b, scope, 1), time))
        return tuple(out)

    def derived_rule(self, sec: SList) -> DerivedDecl:
        if len(sec) != 3 or not isinstance(sec[1], SList):
            raise self._syntax(sec, "'(:derived (name ?x - type) FORMULA)' takes a head and a formula")
        head = sec[1]
        name = self.head(head, "a derived predicate name")
        self.name(head[0], "a predicate")
        ps = self.param_items(head[1:])
        decl = self.preds.get(name) if self.preds is not None else None
        if decl is None:
            raise self._semantic(head[0], f"derived predicate '{head[0].raw}' is not declared in :predicates")
        if len(ps) != len(decl.params):
            raise self._semantic(head, f"derived predicate '{head[0].raw}' is declared with {len(decl.params)} parameters but this rule has {len(ps)}")
        scope = {p.name: p.types for p in ps}
        body = self.formula(sec[2], scope)
        return DerivedDecl(PredicateDecl(name, ps, head.loc), body, sec.loc)

    # ------------------------------------------------------------- problem
    def problem(self, root: SList, domain: Domain | None) -> Problem:
        self.in_domain = False
        _, pname = self._header(root, "problem")
        sections = self._sections(root, _PROBLEM_SECTIONS)
        by_kind: dict[str, list[SList]] = {}
        for key, sec in sections:
            by_kind.setdefault(key, []).append(sec)
        for key, secs in by_kind.items():
            if len(secs) > 1:
                raise self._syntax(secs[1][0], f"section '{key}' appears twice (first at line {secs[0].line})")

        dsec = by_kind.get(":domain")
        if not dsec:
            raise self._syntax(root, "the problem has no '(:domain NAME)' section")
        dsec = dsec[0]
        if len(dsec) != 2:
            raise self._syntax(dsec, "'(:domain NAME)' needs exactly one domain name")
        dname_atom = dsec[1]
        dname = self.name(dname_atom, "the domain name")

        constants: dict[str, ObjectDecl] = {}
        if domain is not None:
            if dname != domain.name:
                raise self._semantic(dname_atom, f"problem '{pname}' is for domain '{dname_atom.raw}' but the domain given is '{domain.display(domain.name)}'")
            self.th = TypeHierarchy(domain)
            constants = domain.constants
            self.preds = dict(domain.predicates)
            self.funcs = domain.functions

        reqs = self.requirements(by_kind.get(":requirements", ()))
        objects: dict[str, ObjectDecl] = {}
        for sec in by_kind.get(":objects", ()):
            self.object_list(sec, objects, "object", constants if domain is not None else None)
        if domain is not None:
            objs = {k: v.type for k, v in constants.items()}
            objs.update((k, v.type) for k, v in objects.items())
            self.objs = objs

        facts: set[GroundAtom] = set()
        fluents: dict[tuple[str, ...], float] = {}
        tils: list[TimedLiteral] = []
        for sec in by_kind.get(":init", ()):
            self.init(sec, facts, fluents, tils)

        goal = TRUE
        goal_loc = None
        gsec = by_kind.get(":goal")
        if gsec:
            g = gsec[0]
            if len(g) != 2:
                raise self._syntax(g, "'(:goal FORMULA)' takes exactly one formula")
            goal_loc = g[1].loc
            goal = TRUE if isinstance(g[1], SList) and not g[1] else self.formula(g[1], {})

        metric = None
        msec = by_kind.get(":metric")
        if msec:
            metric = self.metric(msec[0])

        return Problem(
            name=pname,
            domain_name=dname,
            requirements=reqs,
            objects=objects,
            init_facts=frozenset(facts),
            init_fluents=fluents,
            timed_literals=tuple(tils),
            goal=goal,
            metric=metric,
            spelling=self.spelling,
            source=self.src.file,
            goal_loc=goal_loc,
        )

    def _ground_args(self, args: tuple[Term, ...]) -> tuple[str, ...]:
        return tuple(a.name for a in args)  # terms in init are never variables (scope {})

    def init(self, sec: SList, facts: set, fluents: dict, tils: list) -> None:
        preds, objs, ok = self.preds, self.objs, self._type_ok
        fast = preds is not None and objs is not None
        for item in sec[1:]:
            if not isinstance(item, SList) or not item:
                raise self._syntax(item, "expected a fact such as '(robot_at r2d2 kitchen)' in :init")
            h = self.head(item, "a fact")
            if fast and h in preds:
                # Fast path for the bulk of big problems: a ground atom over known objects
                # whose (object type, parameter type) pairs were already accepted. Anything
                # else falls through to the checked path, which reports the exact error.
                decl = preds[h]
                args = [a.text for a in item[1:] if type(a) is SAtom]
                if len(args) == len(item) - 1 == len(decl.params) and all(
                    a in objs and (objs[a], p.types) in ok for a, p in zip(args, decl.params)
                ):
                    facts.add(GroundAtom(h, tuple(args)))
                    continue
            if h == "at" and len(item) == 3 and isinstance(item[1], SAtom) and _NUM_RE.match(item[1].text) and isinstance(item[2], SList):
                time = float(item[1].text)
                tils.append(TimedLiteral(time, self.init_effect(item[2])))
                continue
            if h == "=":
                key, value = self.init_fluent(item)
                if key in fluents and fluents[key] != value:
                    raise self._semantic(item, f"function value {item[1].raw if isinstance(item[1], SAtom) else '(' + item[1][0].raw + ' ...)'} is given twice with different values")
                fluents[key] = value
                continue
            if h == "not":
                if len(item) != 2 or not isinstance(item[1], SList):
                    raise self._syntax(item, "'(not ...)' in :init takes exactly one atom")
                self.atom(item[1], {})  # checked, then dropped: the initial state is closed-world
                continue
            a = self.atom(item, {})
            facts.add(GroundAtom(a.predicate, self._ground_args(a.args)))

    def init_fluent(self, item: SList) -> tuple[tuple[str, ...], float]:
        if len(item) != 3 or not isinstance(item[1], SList):
            raise self._syntax(item, "expected '(= (function args...) NUMBER)' in :init")
        f = self.fluent(item[1], {})
        v = item[2]
        if not isinstance(v, SAtom) or not _NUM_RE.match(v.text):
            raise self._syntax(v, "the value of a function in :init must be a number")
        return (f.name, *self._ground_args(f.args)), float(v.text)

    def init_effect(self, node: SList) -> Effect:
        h = self.head(node, "a timed literal")
        if h == "not":
            if len(node) != 2 or not isinstance(node[1], SList):
                raise self._syntax(node, "'(not ...)' takes exactly one atom")
            return DeleteEffect(self.atom(node[1], {}))
        if h == "=":
            if len(node) != 3:
                raise self._syntax(node, "expected '(= (function args...) NUMBER)'")
            f = self.fluent(node[1], {})
            return NumericEffect("assign", f, self.num(node[2], {}, 1))
        return AddEffect(self.atom(node, {}))

    def metric(self, sec: SList) -> Metric:
        if len(sec) != 3 or not isinstance(sec[1], SAtom) or sec[1].text not in ("minimize", "maximize"):
            raise self._syntax(sec, "expected '(:metric minimize EXPRESSION)' or '(:metric maximize EXPRESSION)'")
        direction = sec[1].text
        e = sec[2]
        if (isinstance(e, SAtom) and e.text == "total-time") or (
            isinstance(e, SList) and len(e) == 1 and isinstance(e[0], SAtom) and e[0].text == "total-time"
        ):
            return Metric(direction, None, True)
        expr = self.num(e, {}, 0, metric=True)
        return Metric(direction, expr, _mentions_total_time(expr))


def _mentions_total_time(expr: NumExpr) -> bool:
    stack = [expr]
    while stack:
        e = stack.pop()
        if isinstance(e, FluentExpr) and e.name == "total-time":
            return True
        if isinstance(e, BinaryOp):
            stack += (e.left, e.right)
        elif isinstance(e, Negate):
            stack.append(e.arg)
    return False
