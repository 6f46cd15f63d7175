#!/usr/bin/env bash
# Rebuilds every tests/light/*.oso from its .osl with the real OSL 1.14 compiler
# (../shared/tools/oslc; its first run sets up a cache venv). Run from anywhere:
#
#   tests/light/build.sh
#
# The compiled files are committed so that `cargo test` needs no oslc. oslc writes the absolute
# path of Blender's stdosl.h (inside this machine's venv) into %filename hints and source
# comments; that prefix is cut to plain "stdosl.h" so the files do not depend on the machine.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
oslc=${OSLC:-$here/../../../shared/tools/oslc}
cd "$here"
"$oslc" ./*.osl
sed -i -E 's#"[^"]*/(stdosl\.h)"#"\1"#g; s#^\# /[^ ]*/(stdosl\.h:)#\# \1#' ./*.oso
