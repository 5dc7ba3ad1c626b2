#!/bin/sh
# ctest walkthrough_soak (issue 17): the CI version of the soak — a static,
# a textured glTF scene and a morph asset, headless, a new selection for every
# object every frame (LOD level, morph t), validation on (any message fails),
# resident memory sampled every 200 frames; fails if it grows more than
# MAX_GROWTH percent after the first 10 % of the frames.
#   soak.sh RTMESH WALKTHROUGH SOURCE_DIR MESH_DIR WORK_DIR [FRAMES [MAX_GROWTH]]
# The long run (outside CI): FRAMES=100000, MAX_GROWTH=1, --rss-every 1000 (README "Soak").
set -eu
rtmesh=$1 walk=$2 src=$3 meshes=$4 work=$5 frames=${6:-2000} max_growth=${7:-5}
rm -rf "$work" && mkdir -p "$work"
"$rtmesh" bake "$src/samples/data/spot.obj" -o "$work/spot.gltf" >/dev/null
"$rtmesh" bake "$meshes/CesiumMilkTruck.glb" -o "$work/truck.glb" >/dev/null
"$rtmesh" morph-bake "$meshes/spot.obj" "$meshes/bunny.obj" --pairs "$src/tests/data/morph/spot_bunny.pairs.json" \
  -o "$work/spot_bunny.glb" >/dev/null
every=200; [ "$frames" -ge 20000 ] && every=1000
"$walk" "$work/spot.gltf" "$work/spot_bunny.glb" "$work/truck.glb" --headless --frames "$frames" --size 64x64 --no-png \
  --soak --rss-every "$every" --max-rss-growth "$max_growth" --validation --json > "$work/summary.json"
grep -q "\"frames\":$frames" "$work/summary.json"
grep -q '"soak":true' "$work/summary.json"
cat "$work/summary.json"
