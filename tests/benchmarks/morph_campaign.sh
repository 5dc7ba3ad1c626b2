#!/usr/bin/env bash
# The morph quality campaign (issue 25): morph_quality over every ordered pair
# of the six closed genus-0 meshes of tests/data/meshes, default options (no
# pairs: morph_bake_auto), one markdown row per pair on stdout, JSON lines in
# OUT.jsonl. Outside CI (minutes).
#   usage: tests/benchmarks/morph_campaign.sh BUILD_DIR OUT.jsonl [MESH ...]
set -euo pipefail
build=${1:?usage: morph_campaign.sh BUILD_DIR OUT.jsonl [MESH ...]}
out=${2:?usage: morph_campaign.sh BUILD_DIR OUT.jsonl [MESH ...]}
shift 2
root=$(cd "$(dirname "$0")/../.." && pwd)
meshes=("$@")
[ ${#meshes[@]} -gt 0 ] || meshes=(bunny.obj blub_lowres.obj spot.obj armadillo.obj hammer.obj Fox.glb)
: > "$out"
echo "| source -> destination | bake s | hidden/inserted max | triangles/coarser end min | largest drop per 0.01 | self-intersecting % at 0.25 / 0.5 / 0.75 | same, straight blend | max % over t in [0.01, 0.99]: path / straight | end Hausdorff / diag (t = 0, 1) | eval ms per t |"
echo "| --- | ---: | ---: | ---: | ---: | --- | --- | --- | --- | ---: |"
for a in "${meshes[@]}"; do
  for b in "${meshes[@]}"; do
    [ "$a" = "$b" ] && continue
    if ! line=$("$build/bin/morph_quality" "$root/tests/data/meshes/$a" "$root/tests/data/meshes/$b" --json 2>/dev/null); then
      echo "| ${a%.*} -> ${b%.*} | failed | | | | | | |"
      continue
    fi
    echo "$line" >> "$out"
    python3 - "$line" "${a%.*}" "${b%.*}" <<'PY'
import json, sys
d = json.loads(sys.argv[1])
rows = {round(r["t"], 2): r for r in d["rows"]}
si = " / ".join("%.2f" % (100 * rows[t]["self_intersecting_fraction"]) for t in (0.25, 0.5, 0.75))
sl = " / ".join("%.2f" % (100 * rows[t]["self_intersecting_faces_linear"] / max(rows[t]["triangles"], 1)) for t in (0.25, 0.5, 0.75))
mx = "%.2f (t %.2f) / %.2f (t %.2f)" % (100 * d["max_self_intersecting_fraction"], d["max_self_intersecting_t"],
                                      100 * d["max_self_intersecting_fraction_linear"], d["max_self_intersecting_linear_t"])
print("| %s -> %s | %.1f | %.4f | %.3f | %.3f | %s | %s | %s | %.1e, %.1e | %.1f |" % (
    sys.argv[2], sys.argv[3], d["bake_seconds"], d["max_hidden_over_inserted"], d["min_triangles_over_coarser_end"],
    d["max_drop"], si, sl, mx, d["end_hausdorff"][0], d["end_hausdorff"][1], d["eval_ms_mean"]))
PY
  done
done
