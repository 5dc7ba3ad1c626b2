#!/usr/bin/env bash
# Fuzz smoke test (issue 8): builds the libFuzzer targets with clang (ASan +
# UBSan) in BUILD_DIR and runs each for at most SECONDS over its committed seed
# corpus. Exit non-zero on a build failure or on any crash, leak, timeout or
# sanitizer report; the reproducer is left in BUILD_DIR/fuzz-artifacts/.
#
# usage: tests/fuzz/smoke.sh [BUILD_DIR [SECONDS]]   (defaults: build-fuzz, 25)
# env:   CC/CXX (default clang-14/clang++-14), JOBS (ninja -j, default nproc)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build-fuzz}
secs=${2:-25}
targets=(fuzz_asset fuzz_regularize_json fuzz_obj fuzz_pairs_json fuzz_morph_asset fuzz_rebuild)

export CC=${CC:-clang-14} CXX=${CXX:-clang++-14}
if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only -DNDEBUG" \
    "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only -DNDEBUG" \
    -DRTMESH_FUZZ=ON -DRTMESH_SANITIZE=address,undefined -DRTMESH_BUILD_BENCHMARKS=OFF >/dev/null
fi
ninja -C "$build" -j "${JOBS:-$(nproc)}" "${targets[@]}"

mkdir -p "$build/fuzz-artifacts"
status=0
for t in "${targets[@]}"; do
  # New inputs go to a scratch folder (the first corpus argument), never into the committed corpus.
  scratch=$(mktemp -d)
  echo "== $t: ${secs} s over tests/fuzz/corpus/$t" >&2
  if ! "$build/bin/$t" -max_total_time="$secs" -timeout=20 -rss_limit_mb=2048 -print_final_stats=1 \
      -artifact_prefix="$build/fuzz-artifacts/$t-" "$scratch" "$root/tests/fuzz/corpus/$t" \
      >"$build/fuzz-artifacts/$t.log" 2>&1; then
    echo "FAILED $t: see $build/fuzz-artifacts/$t.log" >&2
    tail -40 "$build/fuzz-artifacts/$t.log" >&2
    status=1
  else
    grep -E '^stat::number_of_executed_units|^#[0-9]+.*DONE' "$build/fuzz-artifacts/$t.log" >&2 || true
  fi
  rm -rf "$scratch"
done
exit $status
