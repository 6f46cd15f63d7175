#!/usr/bin/env bash
# Rebuilds the .oso files of the shading tests with the real OSL compiler (see
# shadevm/tests/osl/build.sh for why the stdosl.h path is cut).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
oslc=${OSLC:-$here/../../../shared/tools/oslc}
cd "$here"
"$oslc" ./*.osl
sed -i -E 's#"[^"]*/(stdosl\.h)"#"\1"#g; s#^\# /[^ ]*/(stdosl\.h:)#\# \1#' ./*.oso
