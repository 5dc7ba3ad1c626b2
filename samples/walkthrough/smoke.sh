#!/bin/sh
# ctest walkthrough_headless: bake a static, a textured glTF scene and a morph asset, run a few
# headless frames with validation (any validation message fails the run),
# also with --lod-mode rt and chain, and check that the PNGs and the JSON
# summary are there.
#   smoke.sh RTMESH WALKTHROUGH SOURCE_DIR MESH_DIR WORK_DIR
set -eu
rtmesh=$1 walk=$2 src=$3 meshes=$4 work=$5
rm -rf "$work" && mkdir -p "$work"
"$rtmesh" bake "$src/samples/data/spot.obj" -o "$work/spot.gltf" >/dev/null
"$rtmesh" bake "$meshes/CesiumMilkTruck.glb" -o "$work/truck.glb" >/dev/null  # textured, a node hierarchy
"$rtmesh" morph-bake "$meshes/spot.obj" "$meshes/bunny.obj" --pairs "$src/tests/data/morph/spot_bunny.pairs.json" \
  -o "$work/spot_bunny.glb" >/dev/null
"$walk" "$work/spot.gltf" "$work/spot_bunny.glb" "$work/truck.glb" --headless --frames 8 --size 160x90 -o "$work/frames" \
  --validation --json > "$work/summary.json"
test -f "$work/frames/frame_0000.png" && test -f "$work/frames/frame_0007.png"
grep -q '"frames":8' "$work/summary.json"
grep -q '"mode":"headless"' "$work/summary.json"
# --lod-mode: the two static assets from shared assets (RtLodCache, the meshopt chain), the morph as an instance.
for mode in rt chain; do
  "$walk" "$work/spot.gltf" "$work/spot_bunny.glb" "$work/truck.glb" --headless --frames 4 --size 160x90 \
    -o "$work/frames_$mode" --validation --lod-mode "$mode" --json > "$work/summary_$mode.json"
  grep -q "\"lod_mode\":\"$mode\"" "$work/summary_$mode.json"
  grep -q '"lod_placements":2' "$work/summary_$mode.json"
  grep -Eq '"triangles_mean":[1-9]' "$work/summary_$mode.json"
  test -f "$work/frames_$mode/frame_0003.png"
done
# Bad input: one line on stderr, non-zero exit.
if "$walk" "$work/missing.gltf" --headless 2> "$work/err.txt"; then exit 1; fi
test "$(wc -l < "$work/err.txt")" -eq 1
grep -q 'missing.gltf: no such file' "$work/err.txt"
cat "$work/summary.json"
