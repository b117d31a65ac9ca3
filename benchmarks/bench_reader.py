"""Reader speed on the PlanSys2 corpus: plansys.pddl vs unified-planning 1.3.0's PDDLReader.

For every corpus domain + problem pair (and every domain alone) it prints the median time
of ``read_domain`` + ``read_problem`` (with full checks) and of
``unified_planning.io.PDDLReader().parse_problem(domain, problem)`` measured side by side
in this run, the ratio where both read the files ("UP: rejected" otherwise), the median
ratio, and whether each file stays within the 5 ms target.

Usage: python benchmarks/bench_reader.py [--repeat N] [--up-repeat M]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from tests.test_pddl_corpus import DOMAINS, PAIRS  # noqa: E402  (the corpus pairing table)

CORPUS = REPO.parent / "shared" / "corpus" / "plansys2"
TARGET_MS = 5.0


def _median_ms(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t) * 1000.0)
    return statistics.median(times)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=51, help="runs of our reader per case")
    ap.add_argument("--up-repeat", type=int, default=5, help="runs of UP's reader per case")
    ap.add_argument("--no-big", action="store_true", help="skip the synthetic 10 MB problem")
    args = ap.parse_args()
    if not CORPUS.is_dir():
        print(f"corpus not found at {CORPUS}")
        return 1

    from unified_planning.io import PDDLReader

    from plansys.pddl import read_domain, read_problem

    cases: list[tuple[str, Path, Path | None]] = []
    for prob, dom in sorted(PAIRS.items()):
        cases.append(
            (
                prob.split("__pddl__")[-1].removesuffix(".pddl") + " (" + prob.split("__")[0] + ")",
                CORPUS / dom,
                CORPUS / prob,
            )
        )
    for dom in DOMAINS:
        cases.append(
            (
                dom.split("__")[-1].removesuffix(".pddl") + " [domain] (" + dom.split("__")[0] + ")",
                CORPUS / dom,
                None,
            )
        )

    rows = []
    for label, dom, prob in cases:

        def ours(dom=dom, prob=prob):
            d = read_domain(dom)
            if prob is not None:
                read_problem(prob, d)

        def theirs(dom=dom, prob=prob):
            PDDLReader().parse_problem(str(dom), str(prob) if prob else None)

        ours()  # warm the file cache and imports
        t_ours = _median_ms(ours, args.repeat)
        try:
            theirs()
            t_up: float | None = _median_ms(theirs, args.up_repeat)
        except Exception as exc:  # UP rejects most corpus files; record, do not fail
            t_up = None
            reason = str(exc).splitlines()[0][:40] if str(exc) else type(exc).__name__
        rows.append((label, t_ours, t_up, None if t_up is not None else reason))

    w = max(len(r[0]) for r in rows)
    print(f"{'case':<{w}}  {'plansys ms':>10}  {'UP ms':>9}  {'ratio':>7}  5ms")
    ratios = []
    for label, t_ours, t_up, reason in rows:
        ok = "ok" if t_ours <= TARGET_MS else "SLOW"
        if t_up is None:
            print(f"{label:<{w}}  {t_ours:>10.3f}  {'UP: rejected':>18}  {ok}   ({reason})")
        else:
            ratios.append(t_up / t_ours)
            print(f"{label:<{w}}  {t_ours:>10.3f}  {t_up:>9.2f}  {t_up / t_ours:>6.1f}x  {ok}")
    ours_all = [r[1] for r in rows]
    print()
    print(f"cases: {len(rows)}; read by UP too: {len(ratios)}")
    print(
        f"plansys median {statistics.median(ours_all):.3f} ms, max {max(ours_all):.3f} ms; "
        f"within {TARGET_MS} ms: {sum(t <= TARGET_MS for t in ours_all)}/{len(ours_all)}"
    )
    if ratios:
        print(
            f"median speed-up vs UP on files both read: {statistics.median(ratios):.1f}x "
            f"(min {min(ratios):.1f}x, max {max(ratios):.1f}x)"
        )
    if not args.no_big:
        _big(read_domain, read_problem)
    return 0


def _big(read_domain, read_problem) -> None:
    """A synthetic 10 MB problem (200,000 objects and facts) read with full checks."""
    import tempfile

    n = 200_000
    with tempfile.TemporaryDirectory() as tmp:
        dom = Path(tmp) / "d.pddl"
        dom.write_text("(define (domain d) (:types room) (:predicates (free ?r - room)))")
        prob = Path(tmp) / "p.pddl"
        objs = " ".join(f"room_number_{i:07d}" for i in range(n))
        init = "\n".join(f"(free room_number_{i:07d})" for i in range(n))
        prob.write_text(
            f"(define (problem big) (:domain d)\n(:objects {objs} - room)\n(:init {init})\n(:goal (free room_number_0000001)))"
        )
        d = read_domain(dom)
        ms = _median_ms(lambda: read_problem(prob, d), 3)
        print(
            f"synthetic {prob.stat().st_size / 1e6:.1f} MB problem ({n} objects, {n} facts): median {ms / 1000:.2f} s"
        )


if __name__ == "__main__":
    sys.exit(main())
