"""Does symmetry 0 take every part of the shape across its fixed curve, as a mirror does?

An intrinsic reflection T whose fixed curve Fix splits the surface into two halves that T swaps
moves each point x exactly twice its distance to that curve: any path from x to T(x) crosses
Fix, and the path x → p → T(x) through the nearest fixed point p has length d(x, p) +
d(T p, T x) = 2 d(x, Fix). A map that mirrors the body but flips a limb onto itself (a
leg's inner side sent to its outer side) moves the limb's points far less than that: they stay
on their own side.

For each mesh a `symflow eval --format json` file scores on mirror pairs, its symmetry 0 and
(without `--only-0`) every other global reflection that was found, not composed, this prints:
- `fixed`: the fraction of the vertices T moves less than two median edge lengths;
- `main`: the fraction in Fix: the largest connected piece of those, joined with the pieces
  within `--merge` (0.06 √area) of it;
- `own_side`: of `--probes` random vertices at least `--far` (√area) from Fix, the fraction
  that T moves less than d(x, Fix), half of what a mirror would;
- whether it is a reflection (global, no rotation order, orientation reversed on at least half
  the area, as `characterize` ranks it: the premise above holds only for one);
- the ground truth's verdict on that map (`under_025`, `mean`) and its `confidence`.

Geodesics are Dijkstra on the edges over √area.

`symflow`'s characterize stage measures the same on symmetry 0 of a genus-0 mesh and scales
its confidence by 1 − own_side (`stages/src/characterize/own_side.rs`, `own_side` in
`symmetries.json`; its probes are evenly spaced, at least 0.1 √area from Fix by default).

Usage (numpy and scipy, e.g. the peer venv of ../shared/bench):
    symflow run pipelines/symmetry.ron heldout/shrec07/meshes --out RUN --keep-going
    symflow eval RUN --format json > RUN/eval.json
    python experiments/own_side.py --run RUN --eval RUN/eval.json [--only-0]
"""
import argparse
import json

import numpy as np
import scipy.sparse.csgraph as cg

from meshes import edge_graph, read_off, triangle_areas


def fixed_curve(G, fixed, merge):
    """The largest connected piece of the `fixed` vertices, joined with every other piece that
    comes within `merge` (√area) of it, again until none does, and every vertex's distance to
    that set. A correct map leaves its midline in pieces where it moves it by a few edges;
    `merge` closes such gaps, while a flipped limb's own fixed lines stay apart where they
    are farther than `merge` from the midline."""
    _, label = cg.connected_components(G[fixed][:, fixed], directed=False)
    inside = label == np.bincount(label).argmax()
    while True:
        to_fix = cg.dijkstra(G, indices=fixed[inside], min_only=True)
        near = np.unique(label[~inside & (to_fix[fixed] < merge)])
        if len(near) == 0:
            return fixed[inside], to_fix
        inside |= np.isin(label, near)


def own_side(V, G, h, T, probes, far, merge, rng):
    """(fixed, main, own_side, probes counted) of the vertex map T on the mesh (V over √area,
    G its edge graph, h the median edge length); unmapped vertices (T < 0) are left out."""
    valid = T >= 0
    disp = np.full(len(V), np.inf)
    disp[valid] = np.linalg.norm(V[T[valid]] - V[valid], axis=1)
    fixed = np.where(disp < 2 * h)[0]
    if len(fixed) == 0:
        return 0.0, 0.0, float("nan"), 0
    main, to_fix = fixed_curve(G, fixed, merge)
    pool = np.where(valid & (to_fix > far))[0]
    if len(pool) == 0:
        return len(fixed) / len(V), len(main) / len(V), float("nan"), 0
    p = rng.choice(pool, min(probes, len(pool)), replace=False)
    moved = cg.dijkstra(G, indices=p)[np.arange(len(p)), T[p]]
    return len(fixed) / len(V), len(main) / len(V), float((moved < to_fix[p]).mean()), len(p)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--run", required=True)
    ap.add_argument("--eval", required=True)
    ap.add_argument("--probes", type=int, default=100)
    ap.add_argument("--far", type=float, default=0.05)
    ap.add_argument("--merge", type=float, default=0.06,
                    help="join fixed pieces this near (√area) to the largest; 0: the largest alone")
    ap.add_argument("--only-0", action="store_true", help="symmetry 0 only")
    args = ap.parse_args()
    print("dataset\titem\tid\torigin\treflection\tfixed\tmain\town_side\tprobes\tunder_025\tmean\tconfidence")
    for it in json.load(open(args.eval))["items"]:
        s0 = it.get("symmetry0") or {}
        if it["status"] != "scored" or not (s0.get("score") or {}).get("pairs"):
            continue
        syms = json.load(open(f"{args.run}/{it['item']}/symmetries.json"))["symmetries"]
        scored = {p["id"]: p for p in it["per_symmetry"]}
        V, F = read_off(it["source"])
        V = V / np.sqrt(triangle_areas(V, F).sum())
        G = edge_graph(V, F)
        h = np.median(G.data)
        for s in syms:
            reflection = s["kind"] == "global" and s["order"] is None and s["reversed"] >= 0.5
            if s["id"] != 0 and (args.only_0 or not reflection or s["origin"] == "composition"):
                continue
            T = np.loadtxt(f"{args.run}/{it['item']}/{s['map_file']}", int)
            rng = np.random.default_rng(0)
            fixed, main_, own, n = own_side(V, G, h, T, args.probes, args.far, args.merge, rng)
            p = scored.get(s["id"], {})
            print(f"{it['dataset']}\t{it['item']}\t{s['id']}\t{s['origin']}\t{reflection}\t{fixed:.3f}\t"
                  f"{main_:.3f}\t{own:.3f}\t{n}\t{p.get('under_025')}\t{p.get('mean')}\t"
                  f"{s['confidence']:.2f}", flush=True)


if __name__ == "__main__":
    main()
