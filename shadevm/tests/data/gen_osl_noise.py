#!/usr/bin/env python3
"""Regenerates osl_noise.txt: OSL's noise as Cycles' OSL runs it, printed by the shader.

Needs the bpy wheel from PyPI (Blender 5.0.1, OSL 1.14.7), Python 3.11:
    python3 -m venv env && env/bin/pip install bpy==5.0.1
    PYTHONPATH=env/lib/python3.11/site-packages/bpy/5.0/python/lib/python3.11/site-packages \
        env/bin/python gen_osl_noise.py > osl_noise.txt
It renders one pixel with Cycles and OSL; the shader printf()s, for a table of points, the
inputs and results of every noise call with `%.9g` (enough to round-trip a float). Inputs
of the plain calls are varying (table value + step(2, u), which is 0) so that OSL cannot
fold the calls at compile time; inputs of the derivative calls move with u and v, and their
derivatives are printed with them. Cycles shades several points, so plain lines repeat and
are deduplicated; derivative lines are kept for the first two points. The output is sorted.

Line format: TAG dims kind inputs... | outputs...
  PF  plain, float and vector result:        x y z w | f c0 c1 c2
  PP  periodic, plain:                       x y z w px py pz pw | f c0 c1 c2
  DF  derivatives (val dx dy per input):     x.. y.. z.. w.. | f fdx fdy c0 c0dx c0dy ...
  DP  periodic with derivatives:             x.. y.. z.. w.. px py pz pw | (as DF)
"""
import random
import subprocess
import sys

import bpy

rng = random.Random(1213)


def f32(x):
    import struct
    return struct.unpack("<f", struct.pack("<f", x))[0]


def coord(i):
    k = i % 5
    if k == 0:
        return f32(rng.uniform(-8, 8))
    if k == 1:
        return f32(rng.randint(-5, 5) + rng.choice([0.5, 0.25, 0.001, 0.999]))
    if k == 2:
        return f32(rng.uniform(-300, 300))
    if k == 3:
        return f32(rng.randint(-40, 40) / 8.0)
    return f32(rng.uniform(-2, 2))


N = 40
table = [[coord(i) for i in range(N)] for _ in range(4)]
periods = [[f32(rng.choice([1, 2, 3, 4, 5, 7, 16, 2.5, 0.0, -2.0])) for _ in range(N)] for _ in range(4)]


def arr(name, vals):
    return "float %s[%d] = { %s };" % (name, len(vals), ", ".join("%.9g" % v for v in vals))


domains = {
    1: ("x", "float x = X[i] + z;", "px"),
    2: ("x, y", "float x = X[i] + z; float y = Y[i] + z;", "px, py"),
    3: ("p", "point p = point(X[i] + z, Y[i] + z, Z[i] + z);", "pp"),
    4: ("p, t", "point p = point(X[i] + z, Y[i] + z, Z[i] + z); float t = W[i] + z;", "pp, pt"),
}
dual_domains = {
    1: ("x", "float x = X[i] + 0.37 * u;"),
    2: ("x, y", "float x = X[i] + 0.37 * u; float y = Y[i] + 0.61 * v;"),
    3: ("p", "point p = point(X[i] + 0.37 * u, Y[i] + 0.61 * v, Z[i] + 0.23 * u + 0.11 * v);"),
    4: ("p, t", "point p = point(X[i] + 0.37 * u, Y[i] + 0.61 * v, Z[i] + 0.23 * u + 0.11 * v);"
                " float t = W[i] + 0.29 * v - 0.17 * u;"),
}
G = "%.9g"


def ins(d):
    return {1: ["x", "0.0", "0.0", "0.0"], 2: ["x", "y", "0.0", "0.0"], 3: ["p[0]", "p[1]", "p[2]", "0.0"],
            4: ["p[0]", "p[1]", "p[2]", "t"]}[d]


def dual_ins(d):
    out = []
    for e in ins(d):
        out += [e, "0.0", "0.0"] if e == "0.0" else [e, "Dx(%s)" % e, "Dy(%s)" % e]
    return out


lines = ["shader gen(output color Out = 0) {", "float z = step(2.0, u);",
         arr("X", table[0]), arr("Y", table[1]), arr("Z", table[2]), arr("W", table[3]),
         arr("PX", periods[0]), arr("PY", periods[1]), arr("PZ", periods[2]), arr("PW", periods[3]),
         "for (int i = 0; i < %d; ++i) {" % N,
         "float px = PX[i]; float py = PY[i]; point pp = point(PX[i], PY[i], PZ[i]); float pt = PW[i];"]


def emit(tag, d, kind, inputs, outs):
    fmt = " ".join([G] * len(inputs)) + " | " + " ".join([G] * len(outs))
    lines.append('printf("%s %d %s %s\\n", %s);' % (tag, d, kind, fmt, ", ".join(inputs + outs)))


for d, (args, decl, pargs) in domains.items():
    lines.append("{ " + decl)
    for kind in ["perlin", "uperlin", "cell", "hash", "simplex", "usimplex"]:
        lines.append('{ float f = noise("%s", %s); color c = noise("%s", %s);' % (kind, args, kind, args))
        emit("PF", d, kind, ins(d), ["f", "c[0]", "c[1]", "c[2]"])
        lines.append("}")
    for kind in ["perlin", "uperlin", "cell", "hash"]:
        lines.append('{ float f = pnoise("%s", %s, %s); color c = pnoise("%s", %s, %s);'
                     % (kind, args, pargs, kind, args, pargs))
        per = {1: ["px", "0.0", "0.0", "0.0"], 2: ["px", "py", "0.0", "0.0"], 3: ["pp[0]", "pp[1]", "pp[2]", "0.0"],
               4: ["pp[0]", "pp[1]", "pp[2]", "pt"]}[d]
        emit("PP", d, kind, ins(d) + per, ["f", "c[0]", "c[1]", "c[2]"])
        lines.append("}")
    lines.append("}")

for d, (args, decl) in dual_domains.items():
    pargs = domains[d][2]
    per = {1: ["px", "0.0", "0.0", "0.0"], 2: ["px", "py", "0.0", "0.0"], 3: ["pp[0]", "pp[1]", "pp[2]", "0.0"],
           4: ["pp[0]", "pp[1]", "pp[2]", "pt"]}[d]
    lines.append("{ " + decl)
    for kind in ["perlin", "uperlin", "simplex", "usimplex"]:
        lines.append('{ float f = noise("%s", %s); color c = noise("%s", %s);' % (kind, args, kind, args))
        outs = ["f", "Dx(f)", "Dy(f)"] + sum([["c[%d]" % k, "Dx(c[%d])" % k, "Dy(c[%d])" % k] for k in range(3)], [])
        emit("DF", d, kind, dual_ins(d), outs)
        lines.append("}")
    for kind in ["perlin", "uperlin"]:
        lines.append('{ float f = pnoise("%s", %s, %s); color c = pnoise("%s", %s, %s);'
                     % (kind, args, pargs, kind, args, pargs))
        outs = ["f", "Dx(f)", "Dy(f)"] + sum([["c[%d]" % k, "Dx(c[%d])" % k, "Dy(c[%d])" % k] for k in range(3)], [])
        emit("DP", d, kind, dual_ins(d) + per, outs)
        lines.append("}")
    lines.append("}")
# Unless the output depends on the varying zero, the printf()s never show.
lines += ["}", "Out = color(z + u);", "}"]
source = "\n".join(lines) + "\n"

if len(sys.argv) > 1 and sys.argv[1] == "--source":
    print(source)
    sys.exit(0)

if len(sys.argv) == 1:
    # Render in a child process: OSL prints through C stdio, which this process cannot
    # capture. Keep every distinct plain line, and the derivative lines of the first two
    # shading points (each point prints one block, starting with the same first line).
    raw = subprocess.run([sys.executable, __file__, "--render"], capture_output=True,
                         text=True, check=True).stdout.splitlines()
    raw = [l for l in raw if l[:2] in ("PF", "PP", "DF", "DP")]
    first, block, keep = raw[0], 0, set()
    for l in raw:
        block += l == first
        if l.startswith("P") or block <= 2:
            keep.add(l)
    key = lambda l: (l.split(" | ")[0].split()[:3], l)
    print("\n".join(sorted(keep, key=key)))
    sys.exit(0)

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.shading_system = True
scene.cycles.samples = 1
scene.cycles.use_denoising = False
scene.cycles.max_bounces = 0
scene.render.resolution_x = scene.render.resolution_y = 1
bpy.ops.mesh.primitive_plane_add(size=2)
plane = bpy.context.object
cam_data = bpy.data.cameras.new("cam")
cam_data.type = "ORTHO"
cam = bpy.data.objects.new("cam", cam_data)
scene.collection.objects.link(cam)
cam.location = (0, 0, 5)
scene.camera = cam
text = bpy.data.texts.new("gen.osl")
text.write(source)
mat = bpy.data.materials.new("m")
mat.use_nodes = True
nt = mat.node_tree
for n in list(nt.nodes):
    nt.nodes.remove(n)
script = nt.nodes.new("ShaderNodeScript")
script.mode = "INTERNAL"
script.script = text
emit_node = nt.nodes.new("ShaderNodeEmission")
out = nt.nodes.new("ShaderNodeOutputMaterial")
nt.links.new(script.outputs[0], emit_node.inputs[0])
nt.links.new(emit_node.outputs[0], out.inputs[0])
plane.data.materials.append(mat)
sys.stdout.flush()
bpy.ops.render.render(write_still=False)
# OSL prints through C stdio; flush it before the interpreter's exit can drop the buffer.
import ctypes  # noqa: E402

ctypes.CDLL(None).fflush(None)
