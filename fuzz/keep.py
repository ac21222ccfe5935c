#!/usr/bin/env python3
"""Refreshes the kept corpus of one fuzz target, `fuzz/grown/<target>/`: the fewest inputs
that, added to the generated seeds, cover every feature (edge and counter bucket) of the
seeds, the current corpus and the old kept corpus together.

The seeds are the files of `fuzz/corpus/<target>/` that `make_seeds` named (libFuzzer names
what it finds by the SHA-1 of its bytes, 40 hex digits). They go into an empty folder; then
libFuzzer's `-merge=1` adds, from the corpus and the old kept corpus, only the inputs that
bring a new feature; those replace `fuzz/grown/<target>/`.

    python3 fuzz/keep.py pipeline target/x86_64-unknown-linux-gnu/release/pipeline

Run it from `fuzz/` with a target binary of the current code (the sanitizer-free build is
faster; the choice of build changes which inputs are kept only at the margin).
"""

import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

FOUND = re.compile(r"^[0-9a-f]{40}$")


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    target, binary = sys.argv[1], Path(sys.argv[2]).resolve()
    corpus, kept = Path("corpus") / target, Path("grown") / target
    if not corpus.is_dir():
        print(f"no corpus at {corpus}: run make_seeds first", file=sys.stderr)
        return 1
    with tempfile.TemporaryDirectory(prefix=f"keep-{target}-") as tmp:
        base = Path(tmp) / "base"
        base.mkdir()
        seeds = [p for p in corpus.iterdir() if not FOUND.match(p.name)]
        for p in seeds:
            shutil.copy(p, base / p.name)
        sources = [str(corpus)] + ([str(kept)] if kept.is_dir() else [])
        run = subprocess.run(
            [str(binary), "-merge=1", f"-merge_control_file={tmp}/control", str(base)]
            + sources,
            capture_output=True,
            text=True,
        )
        if run.returncode != 0:
            sys.stderr.write(run.stderr[-4000:])
            print(f"merge failed (exit {run.returncode})", file=sys.stderr)
            return 1
        for line in run.stderr.splitlines():
            if line.startswith("MERGE-OUTER:"):
                print(line)
        new = sorted(p for p in base.iterdir() if FOUND.match(p.name))
        if kept.is_dir():
            shutil.rmtree(kept)
        kept.mkdir(parents=True)
        for p in new:
            shutil.copy(p, kept / p.name)
    size = sum(p.stat().st_size for p in kept.iterdir())
    print(f"{kept}: {len(new)} inputs, {size} bytes, beside {len(seeds)} seeds")
    return 0


if __name__ == "__main__":
    sys.exit(main())
