#!/usr/bin/env python3
"""Where a fuzz target's coverage lies, per crate, and where it grew between two corpora.

libFuzzer prints, with `-print_coverage=1`, one line per instrumented function:
`COVERED_FUNC: hits: H edges: C/T NAME FILE:LINE`. This script sums the covered edges `C`
per origin (symflow's `src/` and `stages/`, each dependency crate, std) in the first dump
(the table is headed by its file name) and, given a second dump, the edges gained per origin
and the functions that gained most. It tells whether a target that still gains coverage
gains it in symflow's code or in a dependency's (for the `pipeline` target, mostly ron's
parser).

Usage (python3 only):
    B=fuzz/target/x86_64-unknown-linux-gnu/release
    $B/pipeline SNAPSHOT_DIR -runs=0 -print_coverage=1 > before.txt 2>&1
    $B/pipeline fuzz/corpus/pipeline -runs=0 -print_coverage=1 > after.txt 2>&1
    python3 fuzz/coverage_by_crate.py before.txt [after.txt]
"""
import collections
import re
import sys

LINE = re.compile(r'(UN)?COVERED_FUNC: hits: \d+ edges: (\d+)/(\d+) (.*) (\S+):(\d+)$')
CRATE = re.compile(r'index\.crates\.io-[0-9a-f]+/([A-Za-z0-9_\-]+?)-\d')


def origin(path):
    for folder, name in (('/stages/src/', 'symflow stages/'), ('/fuzz/', 'fuzz harness'),
                         ('/src/', 'symflow src/')):
        if '/registry/' not in path and '/rustc/' not in path and folder in path:
            return name
    m = CRATE.search(path)
    if m:
        return m.group(1)
    return 'std' if '/rustc/' in path else 'other'


def read(path):
    """{(function, file, line, n): (covered edges, edges)}, n numbering the instances that
    print alike (generic functions)."""
    funcs = {}
    seen = collections.Counter()
    for line in open(path, errors='replace'):
        m = LINE.search(line.strip())
        if m:
            key = (m.group(4), m.group(5), m.group(6))
            seen[key] += 1
            funcs[key + (seen[key],)] = (int(m.group(2)), int(m.group(3)))
    return funcs


def per_origin(funcs):
    agg = collections.defaultdict(lambda: [0, 0])
    for (_, path, _, _), (c, t) in funcs.items():
        agg[origin(path)][0] += c
        agg[origin(path)][1] += t
    return agg


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    a = read(sys.argv[1])
    agg = per_origin(a)
    print(f"covered edges in {sys.argv[1]}")
    print(f"{'origin':<18} {'covered edges':>14}")
    for k, (c, t) in sorted(agg.items(), key=lambda x: -x[1][0]):
        if c:
            print(f'{k:<18} {c:>7} / {t:<7}')
    if len(sys.argv) == 3:
        b = read(sys.argv[2])
        gain = collections.Counter()
        by_func = []
        for key, (c, _) in b.items():
            d = c - a.get(key, (0, 0))[0]
            if d:
                gain[origin(key[1])] += d
                by_func.append((d, key))
        print(f"\nedges gained: {sum(gain.values())}")
        for k, d in gain.most_common():
            print(f'{k:<18} {d:+d}')
        print('\nfunctions that gained most:')
        for d, (name, path, _, _) in sorted(by_func, reverse=True)[:15]:
            print(f'{d:+5d} {name[:90]} ({origin(path)})')


if __name__ == '__main__':
    main()
