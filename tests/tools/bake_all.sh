#!/usr/bin/env bash
# Bakes every mesh of the test data set (tests/data/meshes) with the rtmesh
# CLI, verifies each asset from the file alone, and runs the Khronos
# glTF-Validator on it. EXTRA_DIR (optional) adds every .obj/.gltf/.glb in it.
# usage: bake_all.sh RTMESH_BIN DATA_DIR OUT_DIR VALIDATOR_DIR [EXTRA_DIR]
# env:   RTMESH_BAKE_ALL_SKIP: comma-separated test meshes to leave out (run.sh's
#        ASan stage leaves out the largest; the main build bakes them all)
set -euo pipefail
bin=$1 data=$2 out=$3 validator=$4 extra_dir=${5:-}
mkdir -p "$out"
fail=0
for f in bunny.obj hand_lowres.obj blub_lowres.obj spot.obj skull_lowres.obj armadillo.obj mountain.obj \
         plane_holes.obj hammer.obj torusknot.gltf Fox.glb MorphStressTest.gltf CesiumMilkTruck.glb dragon_res2.obj \
         AnisotropyBarnLamp/AnisotropyBarnLamp.gltf; do
  case ",${RTMESH_BAKE_ALL_SKIP:-}," in *",$f,"*) echo "skip $f (RTMESH_BAKE_ALL_SKIP)"; continue ;; esac
  name=$(basename "${f%.*}")
  ext=gltf; [ "${f##*.}" = glb ] && ext=glb
  extra=(); [ "$f" = dragon_res2.obj ] && extra=(--repair)
  if ! "$bin" bake "$data/$f" -o "$out/$name.$ext" --force --json "${extra[@]}" > "$out/$name.bake.json"; then
    echo "FAIL bake $f"; fail=1; continue
  fi
  if ! "$bin" verify "$out/$name.$ext" --json > "$out/$name.verify.json"; then
    echo "FAIL verify $f: $(cat "$out/$name.verify.json")"; fail=1; continue
  fi
  echo "ok $f: $(cat "$out/$name.verify.json")"
done
# A glTF that needs --repair (degenerate and duplicate faces, a pinched vertex with
# texcoords, colours, a skin and a morph target): it bakes with --repair and validates.
bowtie="$(dirname "$0")/../data/repair/bowtie.gltf"
if ! "$bin" bake "$bowtie" -o "$out/bowtie_repaired.gltf" --force --json --repair > "$out/bowtie.bake.json" ||
   ! "$bin" verify "$out/bowtie_repaired.gltf" --json > "$out/bowtie.verify.json"; then
  echo "FAIL bake --repair bowtie.gltf"; fail=1
else
  echo "ok bowtie.gltf --repair: $(cat "$out/bowtie.verify.json")"
fi
if [ -n "$extra_dir" ] && [ -d "$extra_dir" ]; then
  for path in "$extra_dir"/*.obj "$extra_dir"/*.gltf "$extra_dir"/*.glb; do
    [ -f "$path" ] || continue
    f=$(basename "$path"); name=extra_${f%.*}
    ext=gltf; [ "${f##*.}" = glb ] && ext=glb
    if ! "$bin" bake "$path" -o "$out/$name.$ext" --force --json --repair > "$out/$name.bake.json"; then
      echo "FAIL bake extra $f"; fail=1; continue
    fi
    if ! "$bin" verify "$out/$name.$ext" --json > "$out/$name.verify.json"; then
      echo "FAIL verify extra $f: $(cat "$out/$name.verify.json")"; fail=1; continue
    fi
    echo "ok extra $f: $(cat "$out/$name.verify.json")"
  done
fi
# dragon_res2 without --repair must fail with a one-line error naming an element.
if "$bin" bake "$data/dragon_res2.obj" -o "$out/dragon_norepair.gltf" --force 2> "$out/dragon_norepair.err"; then
  echo "FAIL dragon_res2 baked without --repair"; fail=1
elif [ -e "$out/dragon_norepair.gltf" ] || ! grep -q 'faces\[' "$out/dragon_norepair.err" || [ "$(wc -l < "$out/dragon_norepair.err")" -ne 1 ]; then
  echo "FAIL dragon_res2 error: $(cat "$out/dragon_norepair.err")"; fail=1
else
  echo "ok dragon_res2 without --repair: $(cat "$out/dragon_norepair.err")"
fi
# A morph between meshes of unequal genus is refused in one line before any pair is tried (issue 16).
if "$bin" morph-bake "$data/torusknot.gltf" "$data/bunny.obj" -o "$out/genus.glb" --force 2> "$out/genus.err"; then
  echo "FAIL morph-bake torusknot -> bunny succeeded"; fail=1
elif [ -e "$out/genus.glb" ] || ! grep -q 'genus 1.*genus 0' "$out/genus.err" || [ "$(wc -l < "$out/genus.err")" -ne 1 ]; then
  echo "FAIL morph-bake unequal genus: $(cat "$out/genus.err")"; fail=1
else
  echo "ok morph-bake unequal genus: $(cat "$out/genus.err")"
fi
if [ -d "$validator/node_modules/gltf-validator" ]; then
  NODE_PATH="$validator/node_modules" node "$(dirname "$0")/validate_gltf.js" "$out"/*.gltf "$out"/*.glb || fail=1
else
  echo "FAIL glTF-Validator not installed in $validator (./run.sh installs it with npm)"; fail=1
fi
exit $fail
