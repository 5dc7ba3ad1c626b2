#!/usr/bin/env bash
# Installs meshoptimizer 1.3.0 from npm (WASM, run under node) into DIR for
# lod_bench --meshopt-js DIR: the benchmark's second meshopt anchor beside
# Debian's libmeshoptimizer 0.18 (issue 26). Benchmark-only: no binary of
# rtmesh links it. Needs node and npm (Debian: nodejs, npm) and the network.
#   usage: tests/benchmarks/meshopt_js/install.sh DIR
set -euo pipefail
dir=${1:?usage: install.sh DIR}
command -v node >/dev/null && command -v npm >/dev/null || { echo "install.sh: needs node and npm (apt-get install nodejs npm)" >&2; exit 1; }
mkdir -p "$dir"
npm install --prefix "$dir" --no-audit --no-fund --no-save meshoptimizer@1.3.0 >&2
node -e "import('$dir/node_modules/meshoptimizer/index.js').then(m => m.MeshoptSimplifier.ready).then(() => console.log('meshoptimizer 1.3.0 ready in $dir'))"
