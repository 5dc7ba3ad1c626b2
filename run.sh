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
# device's deletion lists) under ThreadSanitizer: a second build of the engine
# tests only. On by default in CI (CI=true), or with RTMESH_TSAN=1.
run_tsan_tests() {
  local dir="${RTMESH_TSAN_BUILD_DIR:-build-tsan}"
  echo "run.sh: ThreadSanitizer build of the engine tests in $dir" >&2
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRTMESH_SANITIZE=thread \
    -DRTMESH_BUILD_BENCHMARKS=OFF -DRTMESH_BUILD_SAMPLES=OFF >/dev/null
  cmake --build "$dir" -j "$JOBS" --target engine_test
  # Suppressions cover only Mesa's lavapipe and the validation layer's own
  # threads (tests/engine/tsan.supp); everything of ours is checked.
  TSAN_OPTIONS="suppressions=$(pwd)/tests/engine/tsan.supp halt_on_error=1 second_deadlock_stack=1" \
    ctest --test-dir "$dir" --output-on-failure -j "$JOBS" -R '^(RtMesh|Render|External|Context)'
}

# The geometry tests (everything but the Vulkan engine's) under AddressSanitizer
# and UndefinedBehaviorSanitizer. On by default in CI, or with RTMESH_ASAN=1.
run_asan_tests() {
  local dir="${RTMESH_ASAN_BUILD_DIR:-build-asan}"
  echo "run.sh: ASan+UBSan build of the geometry tests in $dir" >&2
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRTMESH_SANITIZE=address,undefined \
    -DRTMESH_BUILD_BENCHMARKS=OFF -DRTMESH_GLTF_VALIDATOR_DIR="$(pwd)/$BUILD_DIR/gltf-validator" >/dev/null
  cmake --build "$dir" -j "$JOBS"
  ASAN_OPTIONS="detect_leaks=1 abort_on_error=1" UBSAN_OPTIONS="print_stacktrace=1 halt_on_error=1" \
    ctest --test-dir "$dir" --output-on-failure -j "$JOBS" \
      -E '^(Closed/CrackTest|Context|External|Frames/GoldenTest|RenderTest|RtMeshInstanceTest|RtMeshStressTest)\.'
}

run_tests() {
  build
  install_validator
  if [ "${CI:-}" = true ] || [ "${RTMESH_ASAN:-0}" = 1 ]; then run_asan_tests; fi
  if [ "${CI:-}" = true ] || [ "${RTMESH_TSAN:-0}" = 1 ]; then run_tsan_tests; fi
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
  if "$bin/rtmesh" --help | grep -q '^  render'; then
    echo "== render a LOD sequence with lavapipe" >&2
    for level in 0.05 0.2 0.5 1; do
      "$bin/rtmesh" render out/spot.gltf -o "out/spot_lod_$level.png" --level "$level" --wireframe --force
    done
  fi
  echo "demo outputs are in $(pwd)/out/:" >&2
  ls -1 out >&2
}

case "${1:-}" in
  demo) demo ;;
  test) run_tests ;;
  build) build ;;
  *) echo "usage: ./run.sh demo|test|build" >&2; exit 2 ;;
esac
