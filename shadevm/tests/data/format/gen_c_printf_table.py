#!/usr/bin/env python3
"""Generates c_printf_table.tsv: what glibc's snprintf prints for C-level specs.

OSL hands its (rewritten) format string to the C library, so glibc is the
reference for nodal-shadevm's formatter. This writes a C program with one
snprintf per case, compiles it with the system `cc`, runs it and stores the
lines `spec<TAB>kind<TAB>value<TAB>output`, where kind is `i` (decimal i32),
`d` (f64 bits as 16 hex digits) or `s` (the string itself).

Run from anywhere: python3 gen_c_printf_table.py  (needs cc and glibc).
"""
import os
import random
import struct
import subprocess
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "c_printf_table.tsv")


def f64_bits(x):
    return struct.unpack("<Q", struct.pack("<d", x))[0]


def f32_to_f64(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


def f32_bits_to_f64_bits(b):
    f = struct.unpack("<f", struct.pack("<I", b))[0]
    return f64_bits(f)


INT_SPECS = [
    "%d", "%i", "%u", "%o", "%x", "%X", "%5d", "%-5d|", "%05d", "%+d", "% d",
    "%.3d", "%.0d", "%#o", "%#x", "%#X", "%#.0o", "%#.0x", "%8.3d", "%-8.3x|",
    "%+05d", "% 05d", "%hd", "%hhd", "%hx", "%hhu", "%-05d|", "%+u", "% x",
    "%#5o", "%#08x", "%#-8X|", "%.5o", "%+.0d", "%012.5d", "%'d", "%0+8i",
]
INT_VALUES = [0, 1, -1, 7, 42, -42, 255, 256, 4095, 65535, 65536, 70000, 300,
              -300, 123456789, 2147483647, -2147483648, -2147483647]

FLOAT_SPECS = [
    "%e", "%E", "%f", "%F", "%g", "%G", "%a", "%A", "%.0e", "%.0f", "%.0g",
    "%.1g", "%.2g", "%.17g", "%.3e", "%.10f", "%#.0f", "%#.0e", "%#g", "%#.3g",
    "%#.0g", "%10.3f", "%-10.3e|", "%010.3f", "%+f", "% e", "%+g", "%08g",
    "%-8g|", "%.20f", "%.30e", "%.0a", "%.1a", "%.3a", "%#a", "%#.0a", "%010a",
    "%+a", "%.15a", "%.20a", "%12.3g", "%-+12.4G|", "% 012.2E", "%#012.4g",
    "%.9g", "%.16e", "%5.1f", "%020.10e", "%lf", "%#G", "%.99f", "%#.2g",
    "%#.1g", "%#.10g", "%#.6e", "%#10.4G",
]
FLOAT_VALUES = [
    0.0, -0.0, 1.0, -1.0, 0.5, 1.5, 2.5, 3.5, 0.125, 0.375, 1e-5, 1e-4, 1.234e-5,
    0.0001, 123456789.0, 1e21, 1e22, 1e-300, 9.9999995, 0.1, 1.0 / 3.0, 2.0 / 3.0,
    100.0, 1e15, 1e16, 1e17, 123.456, 999999.5, 9.5, 0.05, 0.95, 99.95, 1e100,
    5e-324, 2.2250738585072014e-308, 2.225073858507201e-308, 1.7976931348623157e308,
    float("inf"), float("-inf"), float("nan"), -float("nan"), 6.02214076e23,
    -273.15, 0.000123456, 999999.0, 9999995.0, 0.00009999995, 1e-10, 3.0, 15.9375,
    1.0 / 1024.0, 65536.5, 0.9999999999, 999.5, 99999.95, 0.000099999995,
    9.9999995e10, 999999.4,
    # f32 values promoted to double, as OSL passes them
    f32_to_f64(0.1), f32_to_f64(9.9999995), f32_to_f64(3.4028234663852886e38),
    f32_to_f64(1.401298464324817e-45), f32_to_f64(1.1754943508222875e-38),
    f32_to_f64(0.3), f32_to_f64(1e-5), f32_to_f64(16777217.0), f32_to_f64(2.7182818),
]

STR_SPECS = ["%s", "%5s", "%-5s|", "%.2s", "%5.1s", "%.0s", "%-8.3s|", "%+s", "% s", "%#s"]
STR_VALUES = ["hello", "", "a", "OSL printf", "x y"]


def cases():
    out = []
    for s in INT_SPECS:
        for v in INT_VALUES:
            out.append((s, "i", str(v)))
    for s in FLOAT_SPECS:
        for v in FLOAT_VALUES:
            out.append((s, "d", "%016x" % f64_bits(v)))
    for s in STR_SPECS:
        for v in STR_VALUES:
            out.append((s, "s", v))
    rng = random.Random(20240611)
    # Random f32 values over the whole range, and some of "ordinary" size,
    # with random precision 0..=17, promoted to double as OSL does.
    for _ in range(1500):
        if rng.random() < 0.5:
            bits = rng.getrandbits(32)
            if (bits >> 23) & 0xFF == 0xFF:
                continue
            d = f32_bits_to_f64_bits(bits)
        else:
            d = f64_bits(f32_to_f64(rng.uniform(-1000.0, 1000.0) * 10 ** rng.randint(-8, 8)))
        for conv in "efg":
            p = rng.randint(0, 17)
            out.append(("%%.%d%s" % (p, conv), "d", "%016x" % d))
        out.append(("%a", "d", "%016x" % d))
    # Random doubles too (the C-level engine works on doubles).
    for _ in range(400):
        bits = rng.getrandbits(64)
        if (bits >> 52) & 0x7FF == 0x7FF:
            continue
        for conv in "egaf":
            p = rng.randint(0, 17)
            out.append(("%%.%d%s" % (p, conv), "d", "%016x" % bits))
    return out


def c_string(s):
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def main():
    cs = cases()
    lines = [
        "#include <stdio.h>",
        "#include <string.h>",
        "#include <stdint.h>",
        "static char buf[8192];",
        "static void ei(const char* f, int v) { snprintf(buf, sizeof buf, f, v); printf(\"%s\\ti\\t%d\\t%s\\n\", f, v, buf); }",
        "static void ed(const char* f, uint64_t b) { double d; memcpy(&d, &b, 8); snprintf(buf, sizeof buf, f, d);"
        " printf(\"%s\\td\\t%016llx\\t%s\\n\", f, (unsigned long long)b, buf); }",
        "static void es(const char* f, const char* s) { snprintf(buf, sizeof buf, f, s); printf(\"%s\\ts\\t%s\\t%s\\n\", f, s, buf); }",
        "int main(void) {",
    ]
    for spec, kind, value in cs:
        if kind == "i":
            lines.append("ei(%s, %s);" % (c_string(spec), value if value != "-2147483648" else "(-2147483647-1)"))
        elif kind == "d":
            lines.append("ed(%s, 0x%sULL);" % (c_string(spec), value))
        else:
            lines.append("es(%s, %s);" % (c_string(spec), c_string(value)))
    lines.append("return 0; }")
    with tempfile.TemporaryDirectory() as tmp:
        src = os.path.join(tmp, "gen.c")
        exe = os.path.join(tmp, "gen")
        with open(src, "w") as f:
            f.write("\n".join(lines) + "\n")
        subprocess.check_call(["cc", "-O0", "-Wno-format-security", "-o", exe, src])
        data = subprocess.check_output([exe])
    with open(OUT, "wb") as f:
        f.write(data)
    print("wrote %d cases to %s" % (len(cs), OUT))


if __name__ == "__main__":
    main()
