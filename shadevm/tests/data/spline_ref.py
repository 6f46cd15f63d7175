#!/usr/bin/env python3
"""Reference values for tests/vm_spline.rs, written from OSL 1.14's splineimpl.h and
OIIO's fmath.h invert() (not from the VM): float32 arithmetic throughout, and for the
derivatives the analytic slope S'(x) (spline) and 1/S'(x) (inverse) times dx."""
import numpy as np

f = np.float32
BASES = {  # name: (step, matrix)
    "catmull-rom": (1, [[-.5, 1.5, -1.5, .5], [1, -2.5, 2, -.5], [-.5, 0, .5, 0], [0, 1, 0, 0]]),
    "bezier": (3, [[-1, 3, -3, 1], [3, -6, 3, 0], [-3, 3, 0, 0], [1, 0, 0, 0]]),
    "bspline": (1, [[-1 / 6, 3 / 6, -3 / 6, 1 / 6], [3 / 6, -1, 3 / 6, 0], [-3 / 6, 0, 3 / 6, 0],
                    [1 / 6, 4 / 6, 1 / 6, 0]]),
    "hermite": (2, [[2, 1, -2, 1], [-3, -2, 3, -1], [0, 1, 0, 0], [1, 0, 0, 0]]),
    "linear": (1, [[0, 0, 0, 0], [0, 0, 0, 0], [0, -1, 1, 0], [0, 1, 0, 0]]),
    "constant": (1, None),
}


def seg(name, x, n):
    step, m = BASES.get(name, BASES["linear"])
    x = min(max(f(x), f(0)), f(1))
    nsegs = int((n - 4) / step) + 1
    x = x * f(nsegs)
    s = min(max(int(x), 0), nsegs - 1)
    return step, m, nsegs, s, x - f(s)


def spline(name, x, knots, n=None):
    n = n or len(knots)
    step, m, nsegs, s, t = seg(name, x, n)
    if m is None:
        return f(knots[s + 1]), f(0)
    p = [f(knots[s * step + i]) for i in range(4)]
    tk = [f(m[r][0]) * p[0] + f(m[r][1]) * p[1] + f(m[r][2]) * p[2] + f(m[r][3]) * p[3]
          for r in range(4)]
    v = (tk[0] * t + tk[1]) * t + tk[2]
    v = v * t + tk[3]
    slope = (f(3) * tk[0] * t + f(2) * tk[1]) * t + tk[2]  # d/dt
    return v, slope * f(nsegs)  # d/dx


def invert(fn, y, xmin, xmax, maxiters=32, eps=f(1e-6)):
    v0, v1 = fn(xmin), fn(xmax)
    x = xmin
    inc = v0 < v1
    vmin, vmax = (v0, v1) if inc else (v1, v0)
    if not (vmin <= y <= vmax):
        return (xmin if (y < vmin) == inc else xmax), False
    if abs(v0 - v1) < eps:
        return x, True
    for it in range(maxiters):
        t = (y - v0) / (v1 - v0) if it < (3 * maxiters) // 4 else f(.5)
        if not (f(0) < t < f(1)):
            t = f(.5)
        x = xmin * (f(1) - t) + xmax * t
        v = fn(x)
        if (v < y) == inc:
            xmin, v0 = x, v
        else:
            xmax, v1 = x, v
        if abs(xmax - xmin) < eps or abs(v - y) < eps:
            return x, True
    return x, True


def splineinverse(name, y, knots, n=None):
    n = n or len(knots)
    y = f(y)
    step = BASES.get(name, BASES["linear"])[0]
    lo, hi = (1, n - 2) if step == 1 else (0, n - 1)
    k = [f(v) for v in knots]
    inc = k[1] < k[n - 2]
    if (y <= k[lo]) if inc else (y >= k[lo]):
        return f(0)
    if (y >= k[hi]) if inc else (y <= k[hi]):
        return f(1)
    nsegs = int((n - 4) / step) + 1
    r0, x = f(0), f(0)
    for s in range(nsegs):
        r1 = f(1) / f(nsegs) * f(s + 1)
        x, br = invert(lambda t: spline(name, t, k, n)[0], y, r0, r1)
        if br:
            return x
        r0 = r1
    return x


k = [0, 1, 4, 2, 3, 5, 1]
mono = [0, 0.1, 0.5, 0.6, 1.5, 2]
x = f(0.3)
fs = [spline(b, x, k)[0] for b in ["catmull-rom", "bezier", "bspline", "hermite", "linear",
                                   "constant"]]
edges = [spline("catmull-rom", -0.5, k)[0], spline("catmull-rom", 1.0, k)[0],
         spline("catmull-rom", 7.0, k)[0], spline("catmull-rom", x, k, 5)[0],
         spline("nosuchbasis", x, k)[0]]
ck = [(0, 1, 2), (1, 0, 4), (2, 2, 0), (3, 1, 1)]
cs = [spline("bezier", x, [c[j] for c in ck])[0] for j in range(3)]
inv = [splineinverse("linear", .55, mono), splineinverse("catmull-rom", .7, mono),
       splineinverse("bspline", .3, mono), splineinverse("linear", -1, mono),
       splineinverse("linear", 5, mono), splineinverse("bezier", .3, mono, 4)]
print("fs", [float(v) for v in fs])
print("edges", [float(v) for v in edges])
print("cs", [float(v) for v in cs])
print("inv", [float(v) for v in inv])
# A 4x1 grid: u = 0, 1/3, 2/3, 1 with du/dx = 1/3; pixel 1 (u = 1/3).
u, du = f(1) / f(3), f(1) / f(3)
s, ds = spline("catmull-rom", u, k)
si = splineinverse("catmull-rom", u, mono)
# dsi/du = 1 / S'(si)
dsi = du / spline("catmull-rom", si, mono)[1]
dc = [spline("bezier", u, [c[j] for c in ck])[1] * du for j in range(3)]
print("ds", [float(s), float(ds * du), float(si), float(dsi)])
print("dc", [float(v) for v in dc])
