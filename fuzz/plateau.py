#!/usr/bin/env python3
"""Whether a libFuzzer run reached a plateau, from its log.

libFuzzer prints a line `#N NEW cov: C ...` each time an input adds coverage (`C` edges in
all, after `N` executions); with `-fork=J` the parent prints `#N: cov: C ...` after each job,
`N` the executions of all jobs so far and `C` the union of their coverage. This script prints the steps of that curve from the replay of
the kept corpus (`INITED`) on, the executions of the whole run, and the share of the run
since the last gain. We call a run at a plateau when it gained no edge in the last half of
its executions: the tail is flat for as long as the fuzzer took to get there.

With `--chain`, the logs are successive runs resuming the same corpus, read as one run:
executions add up, and a gain is a `cov` above every earlier run's.

With `--trim`, it prints only the lines of a log that this script reads and that change its
answer (the first coverage line, each line where cov rose, the last coverage line and the
final stats), so a run's curve can be kept in the repository (`fuzz/runs/`) and still be read
by `--chain` when the full log, in `/tmp`, is gone with the machine. A kept log starts with a
line `# text-sha256: HASH` (the binary's code); `--chain` refuses logs of different binaries.

Usage (python3 only):
    python3 fuzz/plateau.py LOG [LOG ...]
    python3 fuzz/plateau.py --chain FIRST_LOG SECOND_LOG ...
    python3 fuzz/plateau.py --trim LOG > fuzz/runs/NAME.log
"""
import re
import signal
import sys

STEP = re.compile(r'^#(\d+)(?::|\s+(?:NEW|INITED|REDUCE|RELOAD|pulse|DONE))\s+cov: (\d+)')
RUNS = re.compile(r'^stat::number_of_executed_units:\s+(\d+)')
BINARY = re.compile(r'^# text-sha256: ([0-9a-f]{64})')


def read(path):
    """One pass over the log at `path`: (steps, stats, executions, binary). `steps` lists
    (line, execution, cov, gain) for each coverage line from the first `INITED` (the kept
    corpus replayed) on, `gain` where cov rose above every earlier line; `stats` the final
    stats lines; `binary` the `# text-sha256:` header of a kept log, or None."""
    steps, stats, last_exec, total, hash_, inited, best = [], [], 0, None, None, False, None
    with open(path, errors='replace') as f:
        for line in f:
            line = line.rstrip('\n')
            m = STEP.match(line)
            if m:
                n, cov = int(m.group(1)), int(m.group(2))
                last_exec = max(last_exec, n)
                if 'INITED' in line and not inited:
                    steps, inited, best = [], True, None
                gain = best is None or cov > best
                best = cov if gain else best
                steps.append((line, n, cov, gain))
            elif m := RUNS.match(line):
                stats.append(line)
                total = int(m.group(1))
            elif m := BINARY.match(line):
                hash_ = hash_ or m.group(1)
    return steps, stats, total if total is not None else last_exec, hash_


def curve(path):
    """(steps, executions): `steps` lists (execution, cov) where cov rose."""
    steps, _, total, _ = read(path)
    return [(n, cov) for _, n, cov, gain in steps if gain], total


def report(name, steps, total):
    if not steps:
        print(f'{name}: no coverage lines')
        return
    first, last = steps[0], steps[-1]
    flat = 1 - last[0] / total if total else 0.0
    print(f'{name}: cov {first[1]} -> {last[1]} over {total:,} executions; '
          f'last gain at #{last[0]:,}; flat for the last {100 * flat:.0f}% '
          f'({"plateau" if flat >= 0.5 else "still gaining"})')
    for n, cov in steps[1:]:
        print(f'  #{n:>12,}  cov {cov}')


def trim(path):
    """The lines of the log at `path` that `curve` needs to give the same answer: the first
    coverage line (or `INITED`), each line where cov rose, the last coverage line, and the
    final stats."""
    steps, stats, _, _ = read(path)
    last = len(steps) - 1
    return [line for i, (line, _, _, gain) in enumerate(steps) if gain or i == last] + stats


def main(args):
    if args[0] == '--trim':
        for path in args[1:]:
            print('\n'.join(trim(path)))
    elif args[0] == '--chain':
        hashes = {p: read(p)[3] for p in args[1:]}
        if len({h for h in hashes.values() if h}) > 1:
            listed = '\n'.join(f'  {h or "(no header)"}  {p}' for p, h in hashes.items())
            sys.exit(f'not one chain: the runs were made by different binaries\n{listed}')
        steps, offset = [], 0
        for path in args[1:]:
            s, total = curve(path)
            for n, cov in s:
                if not steps or cov > steps[-1][1]:
                    steps.append((offset + n, cov))
            offset += total
        report(' + '.join(args[1:]), steps, offset)
    else:
        for path in args:
            report(path, *curve(path))


if __name__ == '__main__':
    signal.signal(signal.SIGPIPE, signal.SIG_DFL)  # `| head` ends quietly
    if len(sys.argv) < 2 or sys.argv[1:] in (['--chain'], ['--trim']):
        sys.exit(__doc__)
    main(sys.argv[1:])
