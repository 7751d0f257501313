#!/usr/bin/env python3
"""OMPL's RRTConnect (+ simplification) and RRT* on seaband's 15-sphere cold-start worlds.

The worlds come from the planner's own generator (planner/benches/worlds), exported with

    cargo run --release -p seaband-planner --example export_worlds -- 20 --ours 1.5 > /tmp/worlds.json

and this script runs, for each world and each required clearance c (to the configuration-space
spheres, the surface z = 0 and the seafloor, the same constraint the seaband search uses):

* RRTConnect until solved (1 s limit), then OMPL's simplifySolution();
* RRT* for a fixed time (path-length objective), raw path (and simplified, for information).

State validity is a Python function (the pip wheel has no C++ validity checker for spheres), so
OMPL's times include one Python call per checked state; the script reports how many. Motion
checks are OMPL's discrete ones at `--resolution` of the space's extent; every returned path's
exact clearance (segment-sphere distances) is reported too.

    python3 -m venv /tmp/ompl && /tmp/ompl/bin/pip install ompl
    /tmp/ompl/bin/python scripts/ompl_compare.py /tmp/worlds.json --clearance 1.5 0 --rrtstar-s 1

Output: one line per world and planner, then a summary; `--json out.json` writes every figure.
"""

import argparse
import json
import math
import statistics
import sys
import time

from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou


def clearance_fn(world):
    spheres = [(s["center"][0], s["center"][1], s["center"][2], s["radius"]) for s in world["spheres"]]
    floor = world["seafloor_m"]

    def clearance(x, y, z):
        best = min(z, floor - z)
        for cx, cy, cz, r in spheres:
            d = math.sqrt((x - cx) ** 2 + (y - cy) ** 2 + (z - cz) ** 2) - r
            if d < best:
                best = d
        return best

    return clearance


def segment_clearance(world, a, b):
    """Exact minimum clearance of segment a-b to spheres, surface and seafloor."""
    best = min(a[2], b[2], world["seafloor_m"] - a[2], world["seafloor_m"] - b[2])
    ab = [b[i] - a[i] for i in range(3)]
    l2 = sum(v * v for v in ab)
    for s in world["spheres"]:
        c = s["center"]
        t = 0.0 if l2 == 0 else max(0.0, min(1.0, sum((c[i] - a[i]) * ab[i] for i in range(3)) / l2))
        q = [a[i] + ab[i] * t for i in range(3)]
        d = math.dist(q, c) - s["radius"]
        best = min(best, d)
    return best


def path_stats(world, pts):
    length = sum(math.dist(pts[i], pts[i + 1]) for i in range(len(pts) - 1))
    clear = min(segment_clearance(world, pts[i], pts[i + 1]) for i in range(len(pts) - 1))
    return length, clear


def setup(world, c, resolution):
    space = ob.RealVectorStateSpace(3)
    bounds = ob.RealVectorBounds(3)
    lo, hi = world["box"]
    for i in range(3):
        bounds.setLow(i, lo[i])
        bounds.setHigh(i, hi[i])
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    clearance = clearance_fn(world)
    calls = [0]

    def valid(s):
        calls[0] += 1
        return clearance(s[0], s[1], s[2]) >= c

    ss.setStateValidityChecker(valid)
    ss.getSpaceInformation().setStateValidityCheckingResolution(resolution)
    st = space.allocState()
    gl = space.allocState()
    for i in range(3):
        st[i] = world["start"][i]
        gl[i] = world["goal"][i]
    ss.setStartAndGoalStates(st, gl)
    return ss, calls


def states(ss):
    p = ss.getSolutionPath()
    return [(p.getState(i)[0], p.getState(i)[1], p.getState(i)[2]) for i in range(p.getStateCount())]


def run(world, c, args):
    out = {"seed": world["seed"], "clearance_m": c}
    ss, calls = setup(world, c, args.resolution)
    si = ss.getSpaceInformation()
    ss.setPlanner(og.RRTConnect(si))
    solved = ss.solve(1.0)
    if ss.haveExactSolutionPath():
        plan = ss.getLastPlanComputationTime()
        ss.simplifySolution()
        simp = ss.getLastSimplificationTime()
        length, clear = path_stats(world, states(ss))
        out["rrtconnect"] = {"plan_s": plan, "simplify_s": simp, "total_s": plan + simp,
                             "length_m": length, "clearance_m": clear, "validity_calls": calls[0]}
    else:
        out["rrtconnect"] = None
    ss, calls = setup(world, c, args.resolution)
    si = ss.getSpaceInformation()
    ss.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
    ss.setPlanner(og.RRTstar(si))
    ss.solve(args.rrtstar_s)
    if ss.haveExactSolutionPath():
        raw = states(ss)
        length, clear = path_stats(world, raw)
        ss.simplifySolution()
        slen, sclear = path_stats(world, states(ss))
        out["rrtstar"] = {"time_s": args.rrtstar_s, "length_m": length, "clearance_m": clear,
                          "simplified_length_m": slen, "simplified_clearance_m": sclear,
                          "validity_calls": calls[0]}
    else:
        out["rrtstar"] = None
    ours = world.get("ours")
    if ours is not None and abs(ours["clearance_m"] - c) < 1e-9:
        length, clear = path_stats(world, ours["path"])
        out["ours"] = {"length_m": length, "clearance_m": clear}
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("worlds")
    ap.add_argument("--clearance", type=float, nargs="+", default=[1.5, 0.0])
    ap.add_argument("--rrtstar-s", type=float, default=1.0)
    ap.add_argument("--resolution", type=float, default=0.005,
                    help="motion-check resolution, fraction of the space extent (0.005 = 0.3 m)")
    ap.add_argument("--json")
    args = ap.parse_args()
    ou.setLogLevel(ou.LOG_WARN)
    worlds = json.load(open(args.worlds))
    rows = []
    for c in args.clearance:
        for w in worlds:
            r = run(w, c, args)
            rows.append(r)
            rc, rs, us = r["rrtconnect"], r["rrtstar"], r.get("ours")
            line = f"seed {w['seed']:3} c {c:4.2f}"
            if rc:
                line += f" | RRTConnect+simplify {rc['total_s']*1e3:7.2f} ms len {rc['length_m']:7.3f} clear {rc['clearance_m']:6.3f} calls {rc['validity_calls']}"
            if rs:
                line += f" | RRT* {rs['time_s']} s len {rs['length_m']:7.3f} (simpl. {rs['simplified_length_m']:7.3f}) clear {rs['clearance_m']:6.3f}"
            if us:
                line += f" | ours len {us['length_m']:7.3f} clear {us['clearance_m']:6.3f}"
                if rs:
                    line += f" ratio {us['length_m'] / rs['length_m']:.4f}"
            print(line, flush=True)
        sub = [r for r in rows if r["clearance_m"] == c]
        rct = [r["rrtconnect"]["total_s"] * 1e3 for r in sub if r["rrtconnect"]]
        rcl = [r["rrtconnect"]["length_m"] for r in sub if r["rrtconnect"]]
        rsl = [r["rrtstar"]["length_m"] for r in sub if r["rrtstar"]]
        print(f"== clearance {c}: RRTConnect+simplify {min(rct):.2f}-{max(rct):.2f} ms (median {statistics.median(rct):.2f}), "
              f"mean length {statistics.mean(rcl):.3f}; RRT* {args.rrtstar_s} s mean length {statistics.mean(rsl):.3f}")
        ratios = [r["ours"]["length_m"] / r["rrtstar"]["length_m"] for r in sub if r.get("ours") and r["rrtstar"]]
        if ratios:
            print(f"== ours / RRT*: mean {statistics.mean(ratios):.4f}, max {max(ratios):.4f}, worlds over 1.03: {sum(x > 1.03 for x in ratios)} of {len(ratios)}")
    if args.json:
        json.dump(rows, open(args.json, "w"), indent=1)


if __name__ == "__main__":
    sys.exit(main())
