#!/usr/bin/env python3
"""Work that grows with the node graph grows linearly (docs/conventions.md,
"Linear in the node graph").

For two graph shapes, a parent CHAIN (node i has the one child i+1, 10^6
deep) and a FLAT list (every node a root of the scene), at 10^3, 10^4, 10^5
and 10^6 nodes, runs `validate`, `bake` and `render` of the build under test
and fits t(n) = t0 + b n^k (fit_power); k must stay below the bound.

Why fit t0 and not subtract t(n_min): every command has a constant start-up
(process, ASan's shadow memory, OSMesa's context, Embree's device, the probe
and VPL work of the bake) that does not grow with n and, at 10^3 nodes, is
nearly all of the time. Fitting log t directly would flatten the slope; the
difference t(10^4) - t(10^3) would be mostly noise. t0 as a fitted
parameter, with weights 1/t^2 (timing noise on a shared machine is about
proportional to the time), uses all the sizes for k. Each time is the least
of up to 3 runs (3 under 2 s, 2 under 6 s): with three sizes (a capped
command) the fit is exact and one 2x spike at 10^3 alone would read 2.2.

Why the bound 1.3: a linear cost gives k = 1, n log n about 1.08 over these
sizes, and the page faults of larger heaps gave up to 1.20 on the release
build. For t = t0 + L n + Q n^2 the fitted k passes 1.3 once the quadratic
term is more than about 55% of the time at the largest n (fit_power on
synthetic data: 50% -> 1.26, 60% -> 1.34, 90% -> 1.73); each quadratic term
fixed with this test was above 90% of the time already at 10^5 nodes (the
fit gave 1.48..1.89 over 10^3..10^5 before). docs/conventions.md, "Linear in
the node graph", has the measured table.

Each level is the hostile suite's base level (a floor quad, a metal box, a
point light: tests/hostile/hostile.py level()) grown by N - 3 empty nodes:
CHAIN: the scene's third root is node 3, node i's child is i+1, the last
       child is the box (node 1), so the box lies 10^6 - 2 deep; node 3 is
       BURNISH_metals dynamic, which makes the whole chain and the box
       dynamic (the bake must find one dynamic object: checked, and the
       static floor its only static geometry).
FLAT:  every node a root of the scene; the box is dynamic.

Costs of the larger sizes under the sanitizer build: --cap COMMAND[:GRAPH]=N
caps a command's largest n (said in the output; ctest's caps are in
tests/stress/CMakeLists.txt: the chain keeps 10^6 for validate and render).
Exit 0: every fitted exponent is below the bound and every run succeeded;
1: a bound or a run failed.
"""
import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "hostile"))
import hostile  # noqa: E402  (the base level, shared with the hostile suite)

SIZES = [10**3, 10**4, 10**5, 10**6]
BOUND = 1.3


def make_level(shape, n):
    """The base level grown to n nodes in the given shape, as JSON text."""
    d = hostile.level(dynamic_box=True)
    d["extensionsUsed"] = sorted(set(d["extensionsUsed"]) | {"BURNISH_metals"})
    extra = n - 3
    if shape == "chain":
        nodes = [{"children": [i + 1]} for i in range(3, 3 + extra - 1)]
        nodes.append({"children": [1]})
        nodes[0]["name"] = "chain"
        nodes[0]["extensions"] = {"BURNISH_metals": {"dynamic": True}}
        d["scenes"][0]["nodes"] = [0, 2, 3]
        # the box's own flag is redundant under a dynamic chain: kept, harmless
    else:
        nodes = [{} for _ in range(extra)]
        d["scenes"][0]["nodes"] = list(range(n))
    d["nodes"] += nodes
    return json.dumps(d, separators=(",", ":"))


def run(cmd, timeout):
    t0 = time.monotonic()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=timeout)
    return time.monotonic() - t0, p.returncode, p.stdout.decode(errors="replace")


def fit_power(points):
    """Fit t = a + b n^k to points [(n, t)]: for each k on a grid (0.50 to
    3.00 by 0.005) a >= 0 and b >= 0 by weighted linear least squares with
    weights 1/t^2 (each point by its relative error: timing noise on a shared
    machine is about proportional to the time), and the k of least residual.
    Returns (a, b, k)."""
    best = None
    for step in range(0, 501):
        k = 0.5 + 0.005 * step
        xs = [n ** k for n, _ in points]
        ws = [1.0 / (t * t) for _, t in points]
        sw = sum(ws)
        sx = sum(w * x for w, x in zip(ws, xs))
        sxx = sum(w * x * x for w, x in zip(ws, xs))
        st = sum(w * t for w, (_, t) in zip(ws, points))
        sxt = sum(w * x * t for w, x, (_, t) in zip(ws, xs, points))
        det = sw * sxx - sx * sx
        a_, b_ = ((sxx * st - sx * sxt) / det, (sw * sxt - sx * st) / det) if det > 0 else (-1.0, -1.0)
        if a_ < 0 or b_ < 0:  # the constrained optimum lies on a = 0: b alone
            a_, b_ = 0.0, max(sxt / sxx, 0.0)
        res = sum(w * (t - a_ - b_ * x) ** 2 for w, x, (_, t) in zip(ws, xs, points))
        if best is None or res < best[0]:
            best = (res, a_, b_, k)
    return best[1], best[2], best[3]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--burnish", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--sizes", default=",".join(str(s) for s in SIZES))
    ap.add_argument("--shapes", default="chain,flat")
    ap.add_argument("--commands", default="validate,bake,render")
    ap.add_argument("--cap", action="append", default=[],
                    help="COMMAND[:GRAPH]=N: run COMMAND (on GRAPH, else on both) at sizes up to N only "
                         "(said in the output)")
    ap.add_argument("--bound", type=float, default=BOUND)
    ap.add_argument("--timeout", type=float, default=300.0, help="seconds per run")
    a = ap.parse_args()
    sizes = [int(s) for s in a.sizes.split(",")]
    caps = {}
    for c in a.cap:
        k, v = c.split("=")
        caps[k] = int(v)
    os.makedirs(a.out, exist_ok=True)
    # Under AddressSanitizer: no allocation stack traces, no exit-time leak
    # scan and a 16 MB quarantine (default 256), ASan's own bookkeeping per
    # allocation (about 45% of validate's time at 10^5 nodes, and 2.8 GB of
    # memory at 10^6); memory errors are still caught. Leaks on these paths
    # are the other tiers' to find (the hostile suite runs with them).
    env_asan = os.environ.get("ASAN_OPTIONS")
    os.environ["ASAN_OPTIONS"] = env_asan if env_asan else "malloc_context_size=0:detect_leaks=0:quarantine_size_mb=16"
    print("ASAN_OPTIONS=%s; sizes %s; caps %s" % (os.environ["ASAN_OPTIONS"], sizes,
                                                  ", ".join("%s=%d" % kv for kv in caps.items()) or "none"))
    failures = []
    rows = []
    fits = []
    for shape in a.shapes.split(","):
        times = {c: [] for c in a.commands.split(",")}
        for n in sizes:
            gl = os.path.join(a.out, "%s_%d.gltf" % (shape, n))
            with open(gl, "w") as f:
                f.write(make_level(shape, n))
            for cmd in times:
                cap = caps.get(cmd + ":" + shape, caps.get(cmd))
                if cap is not None and n > cap:
                    continue
                if cmd == "validate":
                    argv = [a.burnish, "validate", gl]
                elif cmd == "bake":
                    argv = [a.burnish, "bake", gl, "-o", os.path.join(a.out, "%s_%d_baked.gltf" % (shape, n)),
                            "--probe-size", "8", "--vpl-paths", "500", "-v"]
                else:
                    argv = [a.burnish, "render", gl, "-o", os.path.join(a.out, "%s_%d.png" % (shape, n)),
                            "--size", "16x16", "-q"]
                # the least of up to 3 runs (interference only adds time): 3 under
                # 2 s, 2 under 6 s, else 1, so that a spike at a small size, where
                # the fit is most sensitive, does not make the slope
                try:
                    dt, rc, out = run(argv, a.timeout)
                    reps = 3 if dt < 2.0 else 2 if dt < 6.0 else 1
                    for _ in range(reps - 1):
                        if rc != 0:
                            break
                        dt2, rc, out = run(argv, a.timeout)
                        dt = min(dt, dt2)
                except subprocess.TimeoutExpired:
                    failures.append("%s %s n=%d: past %.0f s" % (shape, cmd, n, a.timeout))
                    print("%-6s %-9s %8d  TIMEOUT (> %.0f s)" % (shape, cmd, n, a.timeout), flush=True)
                    continue
                ok = rc == 0
                if ok and cmd == "bake":
                    # the dynamic box 10^6 deep is found; the floor is the only static geometry
                    # (and a probe for it: the box 10^6 deep is part of the object)
                    ok = "2 static triangles, 1 dynamic objects, 1 probes" in out
                    if not ok:
                        failures.append("%s bake n=%d: expected 2 static triangles, 1 dynamic object, 1 probe:\n%s"
                                        % (shape, n, out[-2000:]))
                elif not ok:
                    failures.append("%s %s n=%d: exit %d:\n%s" % (shape, cmd, n, rc, out[-2000:]))
                times[cmd].append((n, dt))
                rows.append((shape, cmd, n, dt))
                print("%-6s %-9s %8d %8.2f s%s" % (shape, cmd, n, dt, "" if ok else "  FAILED"), flush=True)
            os.remove(gl)
        for cmd, pts in times.items():
            if len(pts) < 3:
                if pts:
                    failures.append("%s %s: %d sizes, at least 3 needed for a slope" % (shape, cmd, len(pts)))
                continue
            t0, b, k = fit_power(pts)
            fits.append((shape, cmd, pts[-1][0], t0, b, k))
            if not k < a.bound:
                failures.append("%s %s: exponent %.2f (bound %.2f)" % (shape, cmd, k, a.bound))
    print()
    print("graph  command         n  seconds")
    for shape, cmd, n, dt in rows:
        print("%-6s %-9s %8d %8.2f" % (shape, cmd, n, dt))
    print()
    print("fitted t(n) = t0 + b n^k over the sizes run (bound on k: %.2f):" % a.bound)
    for shape, cmd, nmax, t0, b, k in fits:
        cap = caps.get(cmd + ":" + shape, caps.get(cmd))
        capped = " (capped at %d: docs/conventions.md)" % cap if cap is not None and cap < sizes[-1] else ""
        print("  %-6s %-9s up to %8d: t0 = %5.2f s, b n^k = %6.2f s at n = %d, k = %.2f%s"
              % (shape, cmd, nmax, t0, b * nmax ** k, nmax, k, capped))
    if failures:
        print("\nFAILED:")
        for f in failures:
            print("  " + f)
        return 1
    print("\nall exponents below %.2f" % a.bound)
    return 0


if __name__ == "__main__":
    sys.exit(main())
