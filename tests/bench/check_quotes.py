#!/usr/bin/env python3
"""check_quotes.py DOC OUTPUT...: the figures a doc quotes from test output are still what the tests print.

DOC's section "## Design measurements behind the constants" quotes, in ``` blocks, lines that unit
tests print (docs/BENCHMARKS.md says which test prints which). Every non-empty line of those
blocks must appear in a line of one of the OUTPUT files (the tests' stdout, captured by
tests/bench/run.sh), runs of blanks counted as one. A quote may leave columns out: its cells
(split at "|") must appear in that order in one printed line. Prints the count and every stale line; exits 1 when a line is stale, 2 on
bad usage."""
import sys

HEADING = "## Design measurements behind the constants"


def quoted_lines(doc):
    lines, inside, in_section = [], False, False
    for raw in open(doc, encoding="utf-8"):
        line = raw.rstrip("\n")
        if line.startswith("## "):
            in_section = line.strip() == HEADING
            inside = False
            continue
        if not in_section:
            continue
        if line.strip().startswith("```"):
            inside = not inside
            continue
        if inside and line.strip():
            lines.append(line.strip())
    return lines


def cells(quote):
    return [" ".join(c.split()) for c in quote.split("|") if c.strip()]


def in_order(parts, line):
    at = 0
    for p in parts:
        at = line.find(p, at)
        if at < 0:
            return False
        at += len(p)
    return True


def main(argv):
    if len(argv) < 3:
        print(__doc__.splitlines()[0], file=sys.stderr)
        return 2
    printed = []
    for path in argv[2:]:
        for raw in open(path, encoding="utf-8", errors="replace"):
            printed.append(" ".join(raw.split()))
    quotes = quoted_lines(argv[1])
    stale = [q for q in quotes if not any(in_order(cells(q), line) for line in printed)]
    print("check_quotes: %d lines quoted in %s, %d printed by the tests today, %d stale" %
          (len(quotes), argv[1], len(quotes) - len(stale), len(stale)))
    for q in stale:
        print("  stale: " + q)
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
