#!/usr/bin/env bash
# rtmesh: the two README commands.
#   ./run.sh demo   install what is missing, build, run the main job (writes out/)
#   ./run.sh test   install what is missing, build, run the whole test suite (ctest)
#   ./run.sh build  install what is missing, build only
# Binaries go to build/bin/. Set RTMESH_BUILD_DIR to build elsewhere.
set -euo pipefail
cd "$(dirname "$0")"

BUILD_DIR=${RTMESH_BUILD_DIR:-build}
JOBS=${RTMESH_JOBS:-$(nproc)}

# Debian 12 packages the build, the tests and the demo need.
PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libcgal-dev libgmp-dev libmpfr-dev libeigen3-dev coinor-libclp-dev
  libtinygltf-dev nlohmann-json3-dev libglm-dev libstb-dev
  libvulkan-dev glslang-tools mesa-vulkan-drivers vulkan-validationlayers libglfw3-dev
  libosd-dev libmeshoptimizer-dev
  libgtest-dev libgmock-dev libbenchmark-dev topcom
)

install_missing() {
  local missing=() p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "run.sh: installing missing Debian packages: ${missing[*]}" >&2
  local sudo=()
  [ "$(id -u)" -ne 0 ] && sudo=(sudo)
  "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
}

# The Khronos glTF-Validator (npm package gltf-validator), used by the test
# suite; Node.js from Debian when the machine has none.
install_validator() {
  local prefix="$BUILD_DIR/gltf-validator"
  [ -d "$prefix/node_modules/gltf-validator" ] && return 0
  if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
    install_missing nodejs npm
  fi
  mkdir -p "$prefix"
  echo "run.sh: installing gltf-validator (npm) into $prefix" >&2
  npm install --prefix "$prefix" --no-audit --no-fund --loglevel=error gltf-validator@2.0.0-dev.3.10 >&2
}

build() {
  install_missing "${PACKAGES[@]}"
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release ${RTMESH_CMAKE_ARGS:-} >/dev/null
  cmake --build "$BUILD_DIR" -j "$JOBS"
}

# The threading code (the engine's rebuild worker, its index slots, the
# device's deletion lists; the morph bake's two correspondences at once) under
# ThreadSanitizer: a second build of the engine tests and morph_threads_test
# only. On by default in CI (CI=true), or with RTMESH_TSAN=1.
# Sanitizer builds compile at -O1 with line tables only (-g1): the sanitizers'
# recommended level, file:line in every report, and about 40 % less compile
# time than -O2 -g for the CGAL units (CI time).
SAN_FLAGS=(-DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG"
  "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG")

run_tsan_tests() {
  local dir="${RTMESH_TSAN_BUILD_DIR:-build-tsan}"
  echo "run.sh: ThreadSanitizer build of the engine tests in $dir" >&2
  cmake -S . -B "$dir" -G Ninja "${SAN_FLAGS[@]}" -DRTMESH_SANITIZE=thread \
    -DRTMESH_BUILD_BENCHMARKS=OFF -DRTMESH_BUILD_SAMPLES=OFF >/dev/null
  cmake --build "$dir" -j "$JOBS" --target engine_test morph_threads_test
  # Suppressions cover only Mesa's lavapipe and the validation layer's own
  # threads (tests/engine/tsan.supp); everything of ours is checked.
  # The 200-instance stress: 2000 posts per instance here (10k in the main build; CI time).
  RTMESH_STRESS_POSTS=2000 TSAN_OPTIONS="suppressions=$(pwd)/tests/engine/tsan.supp halt_on_error=1 second_deadlock_stack=1" \
    ctest --test-dir "$dir" --output-on-failure -j "$JOBS" -R '^(RtMesh|Render|External|Context|MorphThreads)'
}

# The test suite under AddressSanitizer, UndefinedBehaviorSanitizer and
# LeakSanitizer, the engine's tests included (issue 17). On by default in CI,
# or with RTMESH_ASAN=1. The Vulkan loader unloads the driver and the
# validation layer before LSan's check at exit, which would leave what they
# keep unnamed ("<unknown module>"); the preloaded
# tests/engine/lsan_keep_vk_modules.c keeps those two mapped, so
# tests/engine/lsan.supp suppresses by module name and nothing of ours.
# Left out for time: the two long numeric tests (TOPCOM at 120-150 points, the
# 25.6k-vertex mountain LP) and the walkthrough soak, which run in the main
# build; and install_and_embed, which builds a separate project against the
# installed (here: instrumented) libraries.
run_asan_tests() {
  local dir="${RTMESH_ASAN_BUILD_DIR:-build-asan}"
  echo "run.sh: ASan+UBSan+LSan build of the test suite in $dir" >&2
  cmake -S . -B "$dir" -G Ninja "${SAN_FLAGS[@]}" -DRTMESH_SANITIZE=address,undefined \
    -DRTMESH_BUILD_BENCHMARKS=OFF -DRTMESH_GLTF_VALIDATOR_DIR="$(pwd)/$BUILD_DIR/gltf-validator" >/dev/null
  cmake --build "$dir" -j "$JOBS"
  local keep supp
  keep="$(pwd)/$dir/lib/lsan_keep_vk_modules.so" supp="$(pwd)/tests/engine/lsan.supp"
  # The preloaded helper comes before the ASan runtime in the library list
  # (verify_asan_link_order=0); it intercepts dlclose only.
  local asan="detect_leaks=1 abort_on_error=1 verify_asan_link_order=0"
  # The setup's self-test: a leak of ours, made while the driver and the layer
  # are loaded, is reported in spite of the suppressions.
  if RTMESH_LSAN_SELF_TEST=1 LD_PRELOAD="$keep" ASAN_OPTIONS="detect_leaks=1 verify_asan_link_order=0" LSAN_OPTIONS="suppressions=$supp" \
      "$dir/bin/engine_test" --gtest_filter=LeakCheck.PlantedLeakIsReported >"$dir/lsan_self_test.log" 2>&1 ||
      ! grep -q 'rtmesh_planted_leak' "$dir/lsan_self_test.log"; then
    echo "run.sh: LSan self-test: the planted leak was not reported (see $dir/lsan_self_test.log)" >&2
    return 1
  fi
  echo "run.sh: LSan self-test: the planted leak is reported" >&2
  # rebuild_test and oracle_test: 200 of their 10k random steps per walk (the main build runs them all; CI time).
  # tamper_test and oracle_test's every-asset case: three assets of the fourteen (the main build runs them all).
  # kernel_test: 1M of its 10M predicate cases.
  # The 200-instance stress: 2000 posts per instance (10k in the main build).
  # bake_all_meshes and the per-mesh LOD crack test: without the four largest
  # meshes (14k-30k vertices; the main build runs them).
  RTMESH_BAKE_ALL_SKIP=armadillo.obj,mountain.obj,hammer.obj,dragon_res2.obj \
  RTMESH_TAMPER_ASSETS=bunny.obj,Fox.glb,CesiumMilkTruck.glb RTMESH_ORACLE_ASSETS=bunny.obj,Fox.glb,CesiumMilkTruck.glb \
  RTMESH_REBUILD_STEPS=200 RTMESH_STRESS_POSTS=2000 RTMESH_PREDICATE_CASES=1000000 \
  LD_PRELOAD="$keep" ASAN_OPTIONS="$asan" LSAN_OPTIONS="suppressions=$supp" \
  UBSAN_OPTIONS="print_stacktrace=1 halt_on_error=1" \
    ctest --test-dir "$dir" --output-on-failure -j "$JOBS" \
      -E '^Topcom\.LargeRandom|^DiskMeshLpLarge\.|^walkthrough_soak$|^install_and_embed$|^SharedData/LodMesh\..*/(armadillo|mountain|hammer|dragon_res2)_obj'
}

# libFuzzer smoke (issues 8, 17): the asset loader, the regularize JSON reader, the OBJ reader, the
# pairs JSON, morph assets and the rebuild of altered charts, built with clang-14 + ASan/UBSan, 10 s each over the committed corpora. On
# by default in CI, or with RTMESH_FUZZ=1.
run_fuzz_smoke() {
  install_missing clang-14 libclang-rt-14-dev
  echo "run.sh: fuzz smoke in ${RTMESH_FUZZ_BUILD_DIR:-build-fuzz}" >&2
  JOBS="$JOBS" tests/fuzz/smoke.sh "$(pwd)/${RTMESH_FUZZ_BUILD_DIR:-build-fuzz}" 10
}

run_tests() {
  build
  install_validator
  if [ "${CI:-}" = true ] || [ "${RTMESH_ASAN:-0}" = 1 ]; then run_asan_tests; fi
  if [ "${CI:-}" = true ] || [ "${RTMESH_TSAN:-0}" = 1 ]; then run_tsan_tests; fi
  if [ "${CI:-}" = true ] || [ "${RTMESH_FUZZ:-0}" = 1 ]; then run_fuzz_smoke; fi
  # ctest prints its summary line ("100% tests passed, 0 tests failed out of N").
  ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS" ${RTMESH_CTEST_ARGS:-}
}

demo() {
  build
  mkdir -p out
  local bin="$BUILD_DIR/bin"
  echo "== 2D: the paper's weights (LP) on a regular fan and on the twisted prism (not regular)" >&2
  "$bin/rtmesh" regularize samples/data/fan.json --json > out/fan.json
  "$bin/rtmesh" regularize samples/data/twisted_prism.json --json > out/twisted_prism.json || true
  echo "== bake the bundled mesh (spot.obj): charts, Tutte maps, weights, verified asset" >&2
  "$bin/rtmesh" bake samples/data/spot.obj -o out/spot.gltf --force
  "$bin/rtmesh" verify out/spot.gltf
  "$bin/rtmesh" info out/spot.gltf
  "$bin/rtmesh" bench out/spot.gltf
  echo "== render a LOD sequence with lavapipe" >&2
  for level in 0.05 0.2 0.5 1; do
    "$bin/rtmesh" render out/spot.gltf -o "out/spot_lod_$level.png" --level "$level" --wireframe --force
  done
  echo "== LOD strips: the bake's greedy removal order (the default), then paper Figure 9's curvature keys" >&2
  echo "   and a region of interest at the head; and the greedy vs meshopt_simplify at 10 % and 25 %" >&2
  "$bin/lod_strip" samples/data/spot.obj --key greedy --levels 0.1,0.25,0.5,1 --size 300 --view 1,0.3,0.8 \
    -o out/lod_greedy.png
  "$bin/lod_strip" samples/data/spot.obj --fractions 0.1,0.25 --meshopt --size 300 --view -0.8,0.3,1 \
    -o out/lod_vs_meshopt.png
  "$bin/lod_strip" samples/data/spot.obj --key curvature --levels 0.1,0.25,0.5,1 --size 300 --view 1,0.3,0.8 \
    -o out/lod_curvature.png
  "$bin/lod_strip" samples/data/spot.obj --key roi --roi 0,0.7,-0.45 --levels 0.1,0.25,0.5,1 --size 300 \
    --view 1,0.3,0.8 -o out/lod_roi.png
  echo "== morph (paper §V.A): blub -> spot, different vertex counts and connectivity" >&2
  "$bin/rtmesh" morph-bake samples/data/blub_lowres.obj samples/data/spot.obj \
    --pairs samples/data/blub_lowres_spot.pairs.json -o out/blub_spot.glb --force
  for t in 0 0.25 0.5 0.75 1; do
    "$bin/rtmesh" render out/blub_spot.glb -o "out/blub_spot_t$t.png" --t "$t" --wireframe --force
  done
  "$bin/morph_strip" out/blub_spot.glb --steps 8 --size 300 --view 1,0.3,0.8 -o out/morph_wire.png
  "$bin/morph_strip" out/blub_spot.glb --steps 8 --size 300 --view 1,0.3,0.8 --charts -o out/morph_charts.png
  echo "== contact sheet" >&2
  "$bin/morph_strip" --sheet out/contact_sheet.png out/morph_wire.png out/morph_charts.png \
    out/lod_greedy.png out/lod_curvature.png out/lod_roi.png
  echo "demo outputs are in $(pwd)/out/:" >&2
  ls -1 out >&2
}

case "${1:-}" in
  demo) demo ;;
  test) run_tests ;;
  build) build ;;
  *) echo "usage: ./run.sh demo|test|build" >&2; exit 2 ;;
esac
