"""The command line the A/B benchmarks share (bench_journal.py, bench_service.py): which parts
to run, --quick, --base REV and --reps N. Why: one parser instead of the same hand-rolled
loop in each."""

from __future__ import annotations

import argparse


def parse_args(parts: list[str]) -> tuple[list[str], bool, str | None, int | None]:
    """The command line: the parts to run (all when none is named), --quick, --base REV and
    --reps N; exits 2 naming an unknown part."""
    ap = argparse.ArgumentParser()
    ap.add_argument("parts", nargs="*", metavar="PART", help=f"any of {', '.join(parts)} (default all)")
    ap.add_argument("--quick", action="store_true", help="fewer rounds")
    ap.add_argument("--base", metavar="REV", help="also run this git revision, interleaved")
    ap.add_argument("--reps", type=int, metavar="N", help="rounds")
    args = ap.parse_args()
    which = [p for p in args.parts if p != "all"] or parts
    unknown = [p for p in which if p not in parts]
    if unknown:
        ap.error(f"unknown part {unknown[0]!r}")
    return which, args.quick, args.base, args.reps
