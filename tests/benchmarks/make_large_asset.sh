#!/usr/bin/env bash
# Makes the ~1M-vertex asset of the scale benchmarks (issue 14): armadillo.obj
# of tests/data/meshes refined by 3 levels of Loop subdivision (OpenSubdiv,
# limit surface; 14.6k -> about 930k vertices) and baked. Not committed (about
# 200 MB); rerun it where it is needed.
#   usage: tests/benchmarks/make_large_asset.sh RTMESH OUT.glb [LEVELS]
set -euo pipefail
rtmesh=${1:?usage: make_large_asset.sh RTMESH OUT.glb [LEVELS]}
out=${2:?usage: make_large_asset.sh RTMESH OUT.glb [LEVELS]}
levels=${3:-3}
root=$(cd "$(dirname "$0")/../.." && pwd)
/usr/bin/time -v "$rtmesh" bake "$root/tests/data/meshes/armadillo.obj" --subdiv "$levels" -o "$out" --force --json \
  2> >(grep -E 'Maximum resident|Elapsed' >&2)
