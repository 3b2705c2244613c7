"""The OMPL half of the peer benchmark (bench/peers.sh): reads the cases benches/peers.rs
wrote (JSON lines: global path, polygons, safety margin, exact per-leg optimum, veer's
answers), plans each blocked leg with OMPL 2.0's RRT*, BIT* and AORRTC plus path
simplification at several time budgets, with an exact segment validity checker, and prints
one table per path shape: success, whole-path length over the per-leg optimum, and time.

python bench/peers_ompl.py target/peers/cases.jsonl
"""

import json
import math
import os
import statistics
import sys
import time

from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

PLANNERS = {"RRT*": og.RRTstar, "BIT*": og.BITstar, "AORRTC": og.AORRTC}
BUDGETS_MS = (5, 20, 100)


def seg_dist2(p, a, b):
    """Squared distance from point p to segment a-b."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    l2 = dx * dx + dy * dy
    t = 0.0 if l2 == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2))
    x, y = a[0] + t * dx - p[0], a[1] + t * dy - p[1]
    return x * x + y * y


def cross(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def segments_cross(a, b, c, d):
    d1, d2, d3, d4 = cross(c, d, a), cross(c, d, b), cross(a, b, c), cross(a, b, d)
    return (d1 > 0) != (d2 > 0) and (d3 > 0) != (d4 > 0)


def inside(p, poly):
    hit = False
    for i in range(len(poly)):
        c, d = poly[i - 1], poly[i]
        if (c[1] > p[1]) != (d[1] > p[1]) and p[0] < c[0] + (d[0] - c[0]) * (p[1] - c[1]) / (d[1] - c[1]):
            hit = not hit
    return hit


class Obstacles:
    """Exact clearance tests against polygons inflated by a margin."""

    def __init__(self, polygons, margin):
        self.polygons = polygons
        self.margin2 = margin * margin
        self.boxes = [
            (min(x for x, _ in p) - margin, min(y for _, y in p) - margin,
             max(x for x, _ in p) + margin, max(y for _, y in p) + margin)
            for p in polygons
        ]

    def point_ok(self, p):
        return self.segment_ok(p, p)

    def segment_ok(self, a, b):
        lo_x, hi_x = min(a[0], b[0]), max(a[0], b[0])
        lo_y, hi_y = min(a[1], b[1]), max(a[1], b[1])
        for poly, (x0, y0, x1, y1) in zip(self.polygons, self.boxes):
            if hi_x < x0 or lo_x > x1 or hi_y < y0 or lo_y > y1:
                continue
            if inside(a, poly):
                return False
            for i in range(len(poly)):
                c, d = poly[i - 1], poly[i]
                if segments_cross(a, b, c, d):
                    return False
                if (seg_dist2(a, c, d) < self.margin2 or seg_dist2(b, c, d) < self.margin2
                        or seg_dist2(c, a, b) < self.margin2):
                    return False
        return True


class ExactMotion(ob.MotionValidator):
    def __init__(self, si, obstacles):
        super().__init__(si)
        self.obstacles = obstacles

    def checkMotion(self, s1, s2, *rest):
        return self.obstacles.segment_ok((s1[0], s1[1]), (s2[0], s2[1]))


def plan_leg(start, goal, obstacles, bounds, planner, budget_s):
    """Length of the simplified OMPL path, or None; and the wall time spent."""
    space = ob.RealVectorStateSpace(2)
    b = ob.RealVectorBounds(2)
    b.setLow(0, bounds[0]); b.setHigh(0, bounds[2])
    b.setLow(1, bounds[1]); b.setHigh(1, bounds[3])
    space.setBounds(b)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(lambda s: obstacles.point_ok((s[0], s[1])))
    motion = ExactMotion(si, obstacles)
    si.setMotionValidator(motion)
    si.setup()
    pdef = ob.ProblemDefinition(si)
    s, g = space.allocState(), space.allocState()
    s[0], s[1], g[0], g[1] = start[0], start[1], goal[0], goal[1]
    pdef.setStartAndGoalStates(s, g)
    pdef.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
    p = planner(si)
    p.setProblemDefinition(pdef)
    p.setup()
    t0 = time.perf_counter()
    p.solve(budget_s)
    length = None
    if pdef.hasExactSolution():
        path = pdef.getSolutionPath()
        og.PathSimplifier(si).simplifyMax(path)
        pts = [(path.getState(i)[0], path.getState(i)[1]) for i in range(path.getStateCount())]
        if all(obstacles.segment_ok(pts[i], pts[i + 1]) for i in range(len(pts) - 1)):
            length = path.length()
    return length, time.perf_counter() - t0


def ompl_whole(case, planner, budget_ms):
    path, obstacles = case["path"], Obstacles(case["polygons"], case["margin"])
    xs = [x for x, _ in path] + [x for poly in case["polygons"] for x, _ in poly]
    ys = [y for _, y in path] + [y for poly in case["polygons"] for _, y in poly]
    bounds = (min(xs) - 5, min(ys) - 5, max(xs) + 5, max(ys) + 5)
    blocked = [i for i in range(len(path) - 1) if not obstacles.segment_ok(path[i], path[i + 1])]
    total, spent = 0.0, 0.0
    for i in range(len(path) - 1):
        if i not in blocked:
            total += math.dist(path[i], path[i + 1])
            continue
        length, dt = plan_leg(path[i], path[i + 1], obstacles, bounds, planner, budget_ms / 1e3 / len(blocked))
        spent += dt
        if length is None:
            return None, spent * 1e3
        total += length
    return total, spent * 1e3


def pct(values, p):
    if not values:
        return float("nan")
    values = sorted(values)
    return values[round((len(values) - 1) * p)]


def row(name, results):
    """results: list of (ok, ratio or None, ms)."""
    n = len(results)
    ok = sum(1 for r in results if r[0])
    ratios = [r[1] for r in results if r[1] is not None]
    ms = [r[2] for r in results]
    return (f"| {name} | {ok}/{n} | {pct(ratios, 0.5):.4f} / {pct(ratios, 0.95):.4f} / "
            f"{max(ratios) if ratios else float('nan'):.4f} | {statistics.median(ms):.1f} / {pct(ms, 0.95):.1f} |")


def main():
    ou.setLogLevel(ou.LOG_NONE)
    cases = [json.loads(line) for line in open(sys.argv[1])]
    for shape in ("straight", "bent"):
        subset = [c for c in cases if c["set"] == shape]
        print(f"\n### {shape} global paths, {len(subset)} cases\n")
        print("| planner | success | whole path / per-leg optimum, median / p95 / worst | ms median / p95 |")
        print("|---|---|---|---|")
        for preset in ("default", "paper"):
            res = []
            for c in subset:
                v = c["veer"][preset]
                ratio = v["length"] / c["optimum"] if v["ok"] and c["optimum"] else None
                res.append((v["ok"] or c["optimum"] is None, ratio, v["ms"]))
            print(row(f"veer `{preset}`", res))
        # The exact graph answers every case: with a path, or with the proof that a waypoint
        # lies in a margin (then no path visits every waypoint).
        exact = [(True, 1.0 if c["optimum"] else None, c["optimum_ms"]) for c in subset]
        print(row("exact visibility graph (veer-judge, 96-gon arcs)", exact))
        for name, planner in PLANNERS.items():
            for budget in BUDGETS_MS:
                res = []
                for c in subset:
                    length, ms = ompl_whole(c, planner, budget)
                    ratio = length / c["optimum"] if length is not None and c["optimum"] else None
                    res.append((length is not None or c["optimum"] is None, ratio, ms))
                print(row(f"OMPL {name} + simplify, {budget} ms", res))
        sys.stdout.flush()
    # nanobind reports leaked references of OMPL's bindings at interpreter exit; skip it.
    os._exit(0)


if __name__ == "__main__":
    main()
