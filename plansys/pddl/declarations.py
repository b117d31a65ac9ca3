"""Readers of the declaration sections: requirements, types, constants/objects,
predicates and functions.

Why apart from the grammar of bodies: these sections *fill* the tables that every later
check consults (:class:`~plansys.pddl.checks.CheckingReader`), so they are where
duplicates and conflicting redeclarations are caught, each error naming the first
declaration's line.
"""

from __future__ import annotations

from plansys.pddl.checks import CheckingReader, did_you_mean
from plansys.pddl.lexer import SAtom, SList
from plansys.pddl.model import NUMBER, OBJECT, FunctionDecl, ObjectDecl, PredicateDecl, TypeDecl
from plansys.pddl.requirements import REQUIREMENTS

__all__ = ["DeclarationReader"]


class DeclarationReader(CheckingReader):
    """Reads the sections that declare names (shared by domains and problems)."""

    def requirements(self, secs) -> tuple[str, ...]:
        out: list[str] = []
        for sec in secs:
            for r in sec[1:]:
                if not isinstance(r, SAtom):
                    raise self._syntax(r, "expected a requirement such as ':strips' but found a list")
                if r.text not in REQUIREMENTS:
                    raise self._syntax(
                        r, f"unknown requirement '{r.raw}'{did_you_mean(r.text, REQUIREMENTS)}"
                    )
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
                    raise self._semantic(
                        atom, "'number' is reserved for numeric functions and cannot be a type"
                    )
                prev = types.get(name)
                if prev is not None and name not in implicit:
                    if prev.parent != parent:
                        raise self._semantic(
                            atom,
                            f"type '{atom.raw}' is declared with parent '{parent}' but was declared with parent '{prev.parent}' at line {prev.loc.line}",
                        )
                    continue
                implicit.pop(name, None)
                types[name] = TypeDecl(name, parent, atom.loc)
                if parent != OBJECT and parent not in types:
                    # A parent only named after '-' is a top-level type (usual PDDL reading).
                    types[parent] = TypeDecl(parent, OBJECT, tnode.loc)
                    implicit[parent] = tnode
        return types

    def object_list(
        self,
        sec: SList,
        into: dict[str, ObjectDecl],
        what: str,
        constants: dict[str, ObjectDecl] | None = None,
    ) -> None:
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
                    raise self._semantic(
                        atom,
                        f"{what} '{atom.raw}' is declared as '{typ}' but was declared as '{prev.type}' ({kind}) at line {prev.loc.line if prev.loc else '?'}",
                    )
                if constants and name in constants:
                    continue  # a domain constant repeated in :objects: same object
                raise self._semantic(
                    atom, f"{what} '{atom.raw}' is declared twice (first at line {prev.loc.line})"
                )
            into[name] = ObjectDecl(name, typ, atom.loc)

    def predicate_section(self, sec: SList, predicates: dict[str, PredicateDecl]) -> None:
        for p in sec[1:]:
            if not isinstance(p, SList):
                raise self._syntax(
                    p, f"expected a predicate declaration such as '(name ?x - type)' but found '{p.raw}'"
                )
            name = self.head(p, "a predicate name")
            self.name(p[0], "a predicate")
            if name in predicates:
                first = predicates[name].loc
                raise self._semantic(
                    p[0], f"predicate '{p[0].raw}' is declared twice (first at line {first.line})"
                )
            predicates[name] = PredicateDecl(name, self.param_items(p[1:]), p.loc)

    def function_section(self, sec: SList, functions: dict[str, FunctionDecl]) -> None:
        items = sec[1:]
        pending: list[SList] = []
        i, n = 0, len(items)

        def flush(ftype: str) -> None:
            for f in pending:
                name = self.head(f, "a function name")
                self.name(f[0], "a function")
                if name in functions:
                    raise self._semantic(
                        f[0],
                        f"function '{f[0].raw}' is declared twice (first at line {functions[name].loc.line})",
                    )
                functions[name] = FunctionDecl(name, self.param_items(f[1:]), ftype, f.loc)
            pending.clear()

        while i < n:
            it = items[i]
            if isinstance(it, SAtom) and it.text == "-":
                if not pending or i + 1 >= n:
                    raise self._syntax(
                        it, "'-' in :functions must follow a function and precede its type ('- number')"
                    )
                t = self.type_ref(items[i + 1], allow_either=False)[0]
                if t != NUMBER:
                    if self.th is None or t not in self.th:
                        raise self._semantic(items[i + 1], f"unknown type '{items[i + 1].raw}'")
                flush(t)
                i += 2
                continue
            if not isinstance(it, SList):
                raise self._syntax(
                    it, f"expected a function declaration such as '(name ?x - type)' but found '{it.raw}'"
                )
            pending.append(it)
            i += 1
        flush(NUMBER)
