#!/usr/bin/env bash
# Rebuilds every shadevm/shaders/*.oso from its .osl with the real OSL 1.14 compiler
# (../shared/tools/oslc; its first run sets up a cache venv). Run from anywhere:
#
#   shadevm/shaders/build.sh
#
# The compiled files are committed so that neither `cargo test` nor the renderer needs oslc.
# oslc writes the absolute path of Blender's stdosl.h (inside this machine's venv) into
# %filename hints and source comments; that prefix is cut to plain "stdosl.h" so the files do
# not depend on the machine.
#
# Each .oso also gets, after its "# Compiled by" line, the comment
#   # source: NAME.osl fnv1a64 0123456789abcdef
# the 64-bit FNV-1a hash of the bytes of the .osl it was compiled from. tests/library.rs
# recomputes it, so a .osl edited without running this script fails the tests.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
oslc=${OSLC:-$here/../../../shared/tools/oslc}
cd "$here"
"$oslc" ./*.osl
sed -i -E 's#"[^"]*/(stdosl\.h)"#"\1"#g; s#^\# /[^ ]*/(stdosl\.h:)#\# \1#' ./*.oso
python3 - ./*.osl <<'PY'
import sys
for src in sys.argv[1:]:
    h = 0xcbf29ce484222325
    for b in open(src, 'rb').read():
        h = ((h ^ b) * 0x100000001b3) & 0xffffffffffffffff
    name = src.rsplit('/', 1)[-1]
    oso = src[:-4] + '.oso'
    lines = [l for l in open(oso) if not l.startswith('# source: ')]
    at = next(i + 1 for i, l in enumerate(lines) if l.startswith('# Compiled by'))
    lines.insert(at, f'# source: {name} fnv1a64 {h:016x}\n')
    open(oso, 'w').writelines(lines)
PY
