#!/usr/bin/env python3
"""Chooses the committed seed set of one fuzz target, `fuzz/seeds/<target>/`: at most CAP
inputs (default 40) that cover as many features (edges and counter buckets) as possible of
all the inputs in the given folders (the generated seeds of `make_seeds`, a grown corpus).

libFuzzer's `-merge=1` replays every input once and writes, in its control file, the
features each input reaches (`FT <index> <feature>...`). The greedy set cover below then
takes, at each step, the input that adds the most features not yet covered (ties: the
smaller input), until CAP inputs are taken or none adds anything. It prints how much of the
folders' coverage the kept set reaches.

    python3 seeds.py pipeline target/x86_64-unknown-linux-gnu/release/pipeline corpus/pipeline [MORE...] [--cap 40]

Run it from `fuzz/` with a target binary of the current code (`cargo fuzz build`).
"""

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path


def features(binary: Path, folders: list[str], tmp: Path) -> tuple[list[Path], list[set[int]]]:
    """The inputs of `folders` and the feature set of each, from one merge run."""
    control, empty = tmp / "control", tmp / "empty"
    empty.mkdir()
    run = subprocess.run(
        [str(binary), "-merge=1", f"-merge_control_file={control}", str(empty)] + folders,
        capture_output=True,
        text=True,
    )
    if run.returncode != 0:
        sys.stderr.write(run.stderr[-4000:])
        raise SystemExit(f"merge failed (exit {run.returncode})")
    lines = control.read_text().splitlines()
    n = int(lines[0])
    files = [Path(p) for p in lines[2 : 2 + n]]
    feats: list[set[int]] = [set() for _ in files]
    for line in lines[2 + n :]:
        if line.startswith("FT "):
            parts = line.split()
            feats[int(parts[1])] = {int(f) for f in parts[2:]}
    return files, feats


def greedy(files: list[Path], feats: list[set[int]], cap: int) -> list[int]:
    """Indices of at most `cap` inputs, each adding the most uncovered features."""
    covered: set[int] = set()
    chosen: list[int] = []
    left = set(range(len(files)))
    while left and len(chosen) < cap:
        best = max(left, key=lambda i: (len(feats[i] - covered), -files[i].stat().st_size))
        if not feats[best] - covered:
            break
        chosen.append(best)
        covered |= feats[best]
        left.discard(best)
    return chosen


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("target")
    ap.add_argument("binary", type=Path)
    ap.add_argument("folders", nargs="+")
    ap.add_argument("--cap", type=int, default=40)
    a = ap.parse_args()
    out = Path("seeds") / a.target
    with tempfile.TemporaryDirectory(prefix=f"seeds-{a.target}-") as tmp:
        files, feats = features(a.binary.resolve(), a.folders, Path(tmp))
        chosen = greedy(files, feats, a.cap)
        total = set().union(*feats) if feats else set()
        kept = set().union(*(feats[i] for i in chosen)) if chosen else set()
        if out.is_dir():
            shutil.rmtree(out)
        out.mkdir(parents=True)
        for i in chosen:
            shutil.copy(files[i], out / files[i].name)
    size = sum(p.stat().st_size for p in out.iterdir())
    print(
        f"{out}: {len(chosen)} of {len(files)} inputs, {size} bytes, "
        f"{len(kept)} of {len(total)} features ({100 * len(kept) / max(len(total), 1):.1f}%)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
