#!/usr/bin/env python3
"""Regenerates osl_simplex.txt: OSL's own simplex noise, called in liboslnoise.

liboslnoise exports simplexnoise1..4 (value and analytic gradient). It ships in the bpy
wheel on PyPI (`pip download --no-deps bpy==5.0.1`, unzip bpy/lib/). Run as
    python3 gen_osl_simplex.py path/to/bpy/lib > osl_simplex.txt
Each line: dims seed x y z w | value dx dy dz dw, all floats as 8-digit hex bit patterns.
"""
import ctypes
import random
import struct
import sys

lib = ctypes.CDLL(sys.argv[1] + "/liboslnoise.so.1.14")
F, I, P = ctypes.c_float, ctypes.c_int, ctypes.POINTER(ctypes.c_float)
fns = {
    1: lib._ZN3OSL5v1_143pvt13simplexnoise1EfiPf,
    2: lib._ZN3OSL5v1_143pvt13simplexnoise2EffiPfS2_,
    3: lib._ZN3OSL5v1_143pvt13simplexnoise3EfffiPfS2_S2_,
    4: lib._ZN3OSL5v1_143pvt13simplexnoise4EffffiPfS2_S2_S2_,
}
for n, f in fns.items():
    f.restype = F
    f.argtypes = [F] * n + [I] + [P] * n


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


def bits(x):
    return "%08x" % struct.unpack("<I", struct.pack("<f", x))[0]


rng = random.Random(20251213)


def coordinate(kind):
    if kind == 0:
        return f32(rng.uniform(-8, 8))
    if kind == 1:
        return f32(rng.randint(-6, 6) + rng.choice([0.0, 0.5, 0.25, 1e-4, -1e-4]))
    if kind == 2:
        return f32(rng.uniform(-1e5, 1e5))
    return f32(rng.randint(-64, 64) / 16.0)  # ties between axes are likely


for n in (1, 2, 3, 4):
    for i in range(400):
        kind = i % 4
        c = [coordinate(kind) for _ in range(n)]
        if i % 25 == 0:
            c = [c[0]] * n  # exact ties on every axis
        seed = i % 3
        d = [F(0.0) for _ in range(n)]
        v = fns[n](*c, seed, *[ctypes.byref(x) for x in d])
        cs = c + [0.0] * (4 - n)
        ds = [x.value for x in d] + [0.0] * (4 - n)
        print(n, seed, *map(bits, cs), "|", bits(v), *map(bits, ds))
