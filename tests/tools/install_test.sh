#!/usr/bin/env bash
# install_test.sh — ctest install_and_embed (issue 7): rtmesh as an installed
# package used by a separate CMake project.
#
#   install_test.sh SOURCE_DIR BUILD_DIR WORK_DIR [cmake args for the sample...]
#
# 1. cmake --install BUILD_DIR into WORK_DIR/stage, then move the prefix to
#    WORK_DIR/prefix (the package must be relocatable), and check that no
#    installed CMake file names the source or build folder;
# 2. configure and build samples/embed as its own project with
#    -DCMAKE_PREFIX_PATH=WORK_DIR/prefix (find_package(rtmesh COMPONENTS
#    runtime engine), with Eigen's package hidden), and check that it links
#    neither CLP nor OpenSubdiv;
# 3. bake samples/data/spot.obj with this build's rtmesh, run the sample on
#    the asset (validation layer on when installed), and check its output: the installed shaders were used,
#    two LOD levels gave different triangle counts and non-empty frames, the
#    PNG exists, has the expected size and is not trivial.
# Prints one line per step; exits non-zero with a one-line reason.
set -euo pipefail

if [ $# -lt 3 ]; then
  echo "usage: install_test.sh SOURCE_DIR BUILD_DIR WORK_DIR [cmake args...]" >&2
  exit 2
fi
src=$(cd "$1" && pwd)
build=$(cd "$2" && pwd)
work=$3
shift 3

fail() { echo "install_test: FAIL: $*" >&2; exit 1; }
step() { echo "install_test: $*"; }

rm -rf "$work"
mkdir -p "$work"
work=$(cd "$work" && pwd)
log=$work/log.txt

# ---- 1. install, relocate
cmake --install "$build" --prefix "$work/stage" >"$log" 2>&1 || { tail -5 "$log" >&2; fail "cmake --install $build failed"; }
mv "$work/stage" "$work/prefix"
prefix=$work/prefix
cmakedir=$(dirname "$(find "$prefix" -name rtmeshConfig.cmake -print -quit)")
[ -f "$cmakedir/rtmeshConfig.cmake" ] || fail "no rtmeshConfig.cmake under $prefix"
for f in rtmeshConfigVersion.cmake rtmesh-core-targets.cmake rtmesh-runtime-targets.cmake rtmesh-engine-targets.cmake; do
  [ -f "$cmakedir/$f" ] || fail "$cmakedir/$f missing"
done
for f in include/rt_mesh/asset/gltf.h include/rt_mesh/runtime/rebuilder.h include/engine/gpu/context.h share/rtmesh/shaders/mesh.vert.spv share/rtmesh/shaders/mesh.frag.spv; do
  [ -s "$prefix/$f" ] || fail "$prefix/$f missing"
done
for lib in core weights asset runtime bake engine; do
  ls "$prefix"/lib*/librtmesh_$lib.a >/dev/null 2>&1 || fail "librtmesh_$lib.a missing under $prefix"
done
if grep -l -e "$src" -e "$build" "$cmakedir"/*.cmake >/dev/null 2>&1; then
  fail "installed CMake files name the source or build folder: $(grep -l -e "$src" -e "$build" "$cmakedir"/*.cmake | tr '\n' ' ')"
fi
step "installed to $work/stage and moved to $prefix ($(find "$prefix" -type f | wc -l) files)"

# ---- 2. the sample as a separate project
gen=()
command -v ninja >/dev/null 2>&1 && gen=(-G Ninja)
cmake -S "$src/samples/embed" -B "$work/build" "${gen[@]}" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_DISABLE_FIND_PACKAGE_Eigen3=ON "$@" >>"$log" 2>&1 ||
  { tail -15 "$log" >&2; fail "configuring samples/embed against $prefix failed (log: $log)"; }
grep -q "embed: rtmesh .* from $cmakedir" "$log" || fail "find_package(rtmesh) did not use $cmakedir (log: $log)"
cmake --build "$work/build" --parallel 1 >>"$log" 2>&1 ||
  { grep -m3 -E "error|undefined reference" "$log" >&2 || tail -5 "$log" >&2; fail "building samples/embed failed (log: $log)"; }
exe=$work/build/embed
[ -x "$exe" ] || fail "$exe was not built"
# What the host links: the runtime, asset, core and engine archives, and none
# of the bake's libraries.
link=$(cd "$work/build" && ninja -t commands embed 2>/dev/null | tail -1 || true)
[ -z "$link" ] && link=$(grep -rh "embed" "$work/build"/CMakeFiles/embed.dir/link.txt 2>/dev/null || true)
for bad in libClp libCoinUtils libosdCPU librtmesh_bake librtmesh_weights; do
  case "$link" in *"$bad"*) fail "embed links $bad: $link" ;; esac
done
for good in librtmesh_runtime librtmesh_asset librtmesh_core librtmesh_engine; do
  case "$link" in *"$good"*) ;; *) fail "embed does not link $good: $link" ;; esac
done
for bad in libgmp libmpfr librtmesh_cgal; do
  case "$link" in *"$bad"*) fail "embed links $bad: $link" ;; esac
done
if ldd "$exe" | grep -E -q 'libClp|libCoinUtils|libosdCPU|libgmp|libmpfr'; then
  fail "embed depends on $(ldd "$exe" | grep -E -o 'lib(Clp|CoinUtils|osdCPU|gmp|mpfr)[^ ]*' | tr '\n' ' ')"
fi
# What a game ships: no CGAL code at all (its 2D triangulations are GPL-3).
symbols=$work/embed.nm
nm -C "$exe" >"$symbols" 2>/dev/null || fail "nm $exe failed"
cgal_symbols=$(grep -c 'CGAL::' "$symbols" || true)
[ "$cgal_symbols" -eq 0 ] || fail "embed has $cgal_symbols CGAL:: symbols: $(grep -m3 'CGAL::' "$symbols" | tr '\n' ' ')"
grep -q 'rtm::DynamicRegular' "$symbols" || fail "embed has no rtm::DynamicRegular symbol: is nm reading the right binary?"
step "built samples/embed standalone with find_package(rtmesh COMPONENTS runtime engine) from $cmakedir (no Eigen package; links no CLP, OpenSubdiv, GMP, MPFR, bake or weights; 0 CGAL:: symbols)"

# ---- 3. run it
"$build/bin/rtmesh" bake "$src/samples/data/spot.obj" -o "$work/spot.gltf" >>"$log" 2>&1 || fail "rtmesh bake spot.obj failed (log: $log)"
args=("$work/spot.gltf" -o "$work/embed.png" --levels 0.4,1 --frames 3 --size 256)
for d in /usr/share/vulkan/explicit_layer.d /etc/vulkan/explicit_layer.d /usr/local/share/vulkan/explicit_layer.d; do
  if ls "$d"/*khronos_validation*.json >/dev/null 2>&1; then args+=(--validation); break; fi
done
out=$work/embed.out
"$exe" "${args[@]}" >"$out" 2>"$work/embed.err" || fail "embed exited $?: $(head -1 "$work/embed.err")"
sed 's/^/  /' "$out"
grep -q "shaders from $prefix/share/rtmesh/shaders" "$out" || fail "embed did not load the installed shaders"
grep -q "^embed: teardown:" "$out" || fail "embed did not report its teardown"
mapfile -t tris < <(sed -n 's/^embed: frames: level .*, \([0-9]*\) triangles, coverage \([0-9.]*\)$/\1 \2/p' "$out")
[ "${#tris[@]}" -eq 2 ] || fail "expected 2 'frames:' lines, got ${#tris[@]}"
read -r t0 c0 <<<"${tris[0]}"
read -r t1 c1 <<<"${tris[1]}"
[ "$t0" -lt "$t1" ] || fail "level 0.4 drew $t0 triangles, level 1 drew $t1: LOD did not reduce the mesh"
awk -v a="$c0" -v b="$c1" 'BEGIN { exit !(a > 0.05 && b > 0.05) }' || fail "coverage $c0 / $c1: the mesh hardly shows"

png=$work/embed.png
[ -s "$png" ] || fail "$png missing or empty"
bytes=$(stat -c %s "$png")
[ "$bytes" -gt 4000 ] || fail "$png is only $bytes bytes"
sig=$(head -c 8 "$png" | od -An -tx1 | tr -d ' \n')
[ "$sig" = "89504e470d0a1a0a" ] || fail "$png is not a PNG (signature $sig)"
# IHDR: width and height, big-endian, at bytes 16..23.
w=$((16#$(od -An -tx1 -j16 -N4 "$png" | tr -d ' \n')))
h=$((16#$(od -An -tx1 -j20 -N4 "$png" | tr -d ' \n')))
[ "$w" -eq 512 ] && [ "$h" -eq 256 ] || fail "$png is ${w}x${h}, expected 512x256"
step "ok: $png ${w}x${h}, $bytes bytes; triangles $t0 (level 0.4) < $t1 (level 1); coverage $c0, $c1"
