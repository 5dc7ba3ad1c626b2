#!/bin/sh
# Accepts the current frames as the new goldens (Filament renderdiff style):
# runs the golden frame tests (which always write their actual images), then
# copies build/tests/engine/output/golden/NAME.actual.png over tests/golden/NAME.png.
# Look at the images before committing them.
#   usage: tests/golden/accept.sh [BUILD_DIR]     (default: build)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=${1:-$root/build}
"$build/bin/engine_test" --gtest_filter='Frames/GoldenTest.*' >/dev/null 2>&1 || true
found=0
for f in "$build"/tests/engine/output/golden/*.actual.png; do
  [ -e "$f" ] || continue
  name=$(basename "$f" .actual.png)
  cp "$f" "$here/$name.png"
  echo "accepted $name.png"
  found=1
done
[ "$found" = 1 ] || { echo "accept.sh: no actual images under $build/tests/engine/output/golden" >&2; exit 1; }
