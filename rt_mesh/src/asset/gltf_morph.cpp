// Morph assets: extras.rtmesh.morph and morph target 0, written and read
// (docs/DESIGN.md "Asset format").
#include "gltf_internal.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <system_error>
#include <tuple>
#include <utility>
#include <vector>

namespace rtm::gltf_io {


std::vector<float> flat3(const std::vector<Vec3>& v) {
  std::vector<float> out;
  out.reserve(3 * v.size());
  for (const Vec3& p : v) out.push_back(float(p.x)), out.push_back(float(p.y)), out.push_back(float(p.z));
  return out;
}

void set_bounds(tinygltf::Model& m, int accessor, const std::vector<float>& xyz) {
  std::vector<double> lo(3, std::numeric_limits<double>::infinity()), hi(3, -std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < xyz.size(); ++i)
    lo[i % 3] = std::min(lo[i % 3], double(xyz[i])), hi[i % 3] = std::max(hi[i % 3], double(xyz[i]));
  m.accessors[std::size_t(accessor)].minValues = lo;
  m.accessors[std::size_t(accessor)].maxValues = hi;
}

/// extras.rtmesh.morph, and morph target 0 (t = 1 positions and normals as
/// displacements) on the primitive.
tinygltf::Value morph_extras(BulkWriter& w, const MorphMesh& mm, tinygltf::Model& m, tinygltf::Primitive& prim,
                             std::size_t mesh_index) {
  const std::size_t nu = mm.position0.size();
  const std::vector<float> n0 = flat3(morph_vertex_normals(mm, false)), n1 = flat3(morph_vertex_normals(mm, true));
  std::vector<float> dp(3 * nu), dn(3 * nu);
  const std::vector<float> p0 = flat3(mm.position0), p1 = flat3(mm.position1);
  for (std::size_t i = 0; i < 3 * nu; ++i) dp[i] = p1[i] - p0[i], dn[i] = n1[i] - n0[i];
  prim.attributes["NORMAL"] = w.f32(n0, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
  const int pos_target = w.f32(dp, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
  set_bounds(m, pos_target, dp);
  const int nrm_target = w.f32(dn, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
  prim.targets.clear();
  prim.targets.push_back({{"POSITION", pos_target}, {"NORMAL", nrm_target}});
  m.meshes[mesh_index].weights = {0.0};

  const auto& c = mm.charts;
  const std::vector<std::uint32_t> verts = concat(c, &MorphChart::vertices), bnd = concat(c, &MorphChart::boundary);
  const std::vector<float> uv0 = concat(c, &MorphChart::uv0), uv1 = concat(c, &MorphChart::uv1);
  const std::vector<float> w0 = concat(c, &MorphChart::weight0), w1 = concat(c, &MorphChart::weight1);
  const std::vector<std::uint32_t> vert_off = prefix_offsets(c, &MorphChart::vertices);
  const std::vector<std::uint32_t> bnd_off = prefix_offsets(c, &MorphChart::boundary);
  std::vector<std::uint32_t> dst_idx;
  for (const Tri& t : mm.destination_triangles) dst_idx.insert(dst_idx.end(), t.begin(), t.end());
  tinygltf::Value::Object o;
  o["version"] = tinygltf::Value(kMorphVersion);
  o["source_vertices"] = tinygltf::Value(int(mm.source_vertices));
  o["threshold"] = tinygltf::Value(double(mm.threshold));
  o["negative_weight"] = tinygltf::Value(double(mm.negative_weight));
  o["w_min0"] = tinygltf::Value(w.f32(mm.decide0, TINYGLTF_TYPE_SCALAR));
  o["w_min1"] = tinygltf::Value(w.f32(mm.decide1, TINYGLTF_TYPE_SCALAR));
  o["chart_count"] = tinygltf::Value(int(mm.charts.size()));
  o["chart_vertex_offsets"] = tinygltf::Value(w.u32(vert_off));
  o["chart_vertices"] = tinygltf::Value(w.u32(verts));
  o["chart_uv0"] = tinygltf::Value(w.f32(uv0, TINYGLTF_TYPE_VEC2));
  o["chart_uv1"] = tinygltf::Value(w.f32(uv1, TINYGLTF_TYPE_VEC2));
  o["chart_weight0"] = tinygltf::Value(w.f32(w0, TINYGLTF_TYPE_SCALAR));
  o["chart_weight1"] = tinygltf::Value(w.f32(w1, TINYGLTF_TYPE_SCALAR));
  o["boundary_offsets"] = tinygltf::Value(w.u32(bnd_off));
  if (!bnd.empty()) o["boundary"] = tinygltf::Value(w.u32(bnd));
  o["destination_vertex"] = tinygltf::Value(w.u32(mm.destination_vertex));
  o["destination_indices"] = tinygltf::Value(w.u32(dst_idx));
  for (const auto& [key, tris] : {std::pair{"source_input_indices", &mm.source_input_triangles},
                                  std::pair{"destination_input_indices", &mm.destination_input_triangles}}) {
    if (tris->empty()) continue;
    std::vector<std::uint32_t> idx;
    for (const Tri& t : *tris) idx.insert(idx.end(), t.begin(), t.end());
    o[key] = tinygltf::Value(w.u32(idx));
  }
  if (!mm.corners.empty()) o["corners"] = tinygltf::Value(w.u32(mm.corners));
  if (mm.path_keys > 0) {
    o["path_keys"] = tinygltf::Value(int(mm.path_keys));
    o["path_offsets"] = tinygltf::Value(w.f32(flat3(mm.path_offsets), TINYGLTF_TYPE_VEC3));
  }
  auto similarity = [](const Similarity& s) {
    tinygltf::Value::Object al;
    tinygltf::Value::Array rot, tr;
    for (double r : s.rotation) rot.emplace_back(r);
    for (double t : s.translation) tr.emplace_back(t);
    al["scale"] = tinygltf::Value(s.scale);
    al["rotation"] = tinygltf::Value(std::move(rot));
    al["translation"] = tinygltf::Value(std::move(tr));
    return tinygltf::Value(std::move(al));
  };
  o["alignment"] = similarity(mm.alignment);
  if (!mm.end_pose.identity()) o["end_pose"] = similarity(mm.end_pose);
  return tinygltf::Value(std::move(o));
}

Result<std::shared_ptr<const MorphMesh>> read_morph(const tinygltf::Model& m, const json& r, const SourcePrimitive& sp,
                                                    const tinygltf::Primitive& prim, const std::string& X) {
  if (!r.is_object()) return make_error(X + ": not an object");
  const ExtrasReader rd(m, r, X);
  if (auto s = rd.version(kMorphVersion); !s) return s.error();
  auto u32s = [&](const char* key, bool required) { return rd.u32s(key, required); };
  auto f32s = [&](const char* key, int type) { return rd.f32s(key, true, type); };
  auto integer = [&](const char* key, std::int64_t lo, std::int64_t hi) { return rd.integer(key, lo, hi); };
  auto number = [&](const char* key) { return rd.number(key); };
  auto mm = std::make_shared<MorphMesh>();
  const std::size_t nu = sp.mesh.positions.size();
  auto sv = integer("source_vertices", 0, std::int64_t(nu));
  if (!sv) return sv.error();
  auto charts = integer("chart_count", 0, std::numeric_limits<std::int32_t>::max());
  if (!charts) return charts.error();
  auto thr = number("threshold");
  if (!thr) return thr.error();
  auto neg = number("negative_weight");
  if (!neg) return neg.error();
  mm->source_vertices = std::uint32_t(*sv);
  mm->threshold = float(*thr);
  mm->negative_weight = float(*neg);
  auto d0 = f32s("w_min0", TINYGLTF_TYPE_SCALAR);
  if (!d0) return d0.error();
  auto d1 = f32s("w_min1", TINYGLTF_TYPE_SCALAR);
  if (!d1) return d1.error();
  if (d0->size() != nu || d1->size() != nu)
    return make_error(X + ".w_min0/w_min1: " + str(d0->size()) + "/" + str(d1->size()) + " entries for " + str(nu) +
                      " vertices");
  mm->decide0 = std::move(d0.value());
  mm->decide1 = std::move(d1.value());
  // Positions: POSITION at t = 0, plus morph target 0's displacement.
  if (prim.targets.empty() || !prim.targets[0].count("POSITION"))
    return make_error(X + ": the primitive has no morph target 0 with POSITION");
  auto disp = read_floats(m, prim.targets[0].at("POSITION"), X + ": targets[0].POSITION:", TINYGLTF_TYPE_VEC3);
  if (!disp) return disp.error();
  if (disp->size() != 3 * nu)
    return make_error(X + ": targets[0].POSITION has " + str(disp->size() / 3) + " entries for " + str(nu) +
                      " vertices");
  mm->position0 = sp.mesh.positions;
  mm->position1.resize(nu);
  for (std::size_t v = 0; v < nu; ++v) {
    const Vec3 p = sp.mesh.positions[v];
    // As the GPU does it: float position + float displacement.
    mm->position1[v] = {double(float(p.x) + (*disp)[3 * v]), double(float(p.y) + (*disp)[3 * v + 1]),
                        double(float(p.z) + (*disp)[3 * v + 2])};
  }
  auto verts = u32s("chart_vertices", true);
  if (!verts) return verts.error();
  // Both ends' uv (VEC2) and weights (SCALAR), concatenated over the charts.
  std::vector<float> uv0, uv1, w0, w1;
  for (const auto& [key, out, type] : {std::tuple{"chart_uv0", &uv0, TINYGLTF_TYPE_VEC2},
                                       std::tuple{"chart_uv1", &uv1, TINYGLTF_TYPE_VEC2},
                                       std::tuple{"chart_weight0", &w0, TINYGLTF_TYPE_SCALAR},
                                       std::tuple{"chart_weight1", &w1, TINYGLTF_TYPE_SCALAR}}) {
    auto values = f32s(key, type);
    if (!values) return values.error();
    *out = std::move(values.value());
  }
  auto bnd = u32s("boundary", false);
  if (!bnd) return bnd.error();
  const std::size_t K = std::size_t(*charts), total = verts->size();
  auto off = rd.offsets("chart_vertex_offsets", K, total, "chart_vertices");
  if (!off) return off.error();
  auto boff = rd.offsets("boundary_offsets", K, bnd->size(), "boundary");
  if (!boff) return boff.error();
  if (uv0.size() != 2 * total || uv1.size() != 2 * total || w0.size() != total || w1.size() != total)
    return make_error(X + ": chart_uv0/uv1/weight0/weight1 do not match chart_vertices (" + str(total) + ")");
  for (std::size_t c = 0; c < K; ++c) {
    const std::size_t a = (*off)[c], b = (*off)[c + 1];
    mm->charts.push_back({slice(*verts, a, b), slice(uv0, a, b, 2), slice(uv1, a, b, 2), slice(w0, a, b),
                          slice(w1, a, b), slice(*bnd, (*boff)[c], (*boff)[c + 1])});
  }
  auto dv = u32s("destination_vertex", true);
  if (!dv) return dv.error();
  auto di = u32s("destination_indices", true);
  if (!di) return di.error();
  if (di->size() % 3 != 0) return make_error(X + ".destination_indices: count not a multiple of 3");
  mm->destination_vertex = std::move(dv.value());
  for (std::size_t i = 0; i < di->size(); i += 3) mm->destination_triangles.push_back({(*di)[i], (*di)[i + 1], (*di)[i + 2]});
  for (const auto& [key, tris] : {std::pair{"source_input_indices", &mm->source_input_triangles},
                                  std::pair{"destination_input_indices", &mm->destination_input_triangles}}) {
    auto idx = u32s(key, false);
    if (!idx) return idx.error();
    if (idx->size() % 3 != 0) return make_error(X + "." + key + ": count not a multiple of 3");
    for (std::size_t i = 0; i < idx->size(); i += 3) tris->push_back({(*idx)[i], (*idx)[i + 1], (*idx)[i + 2]});
  }
  auto corners = u32s("corners", false);
  if (!corners) return corners.error();
  mm->corners = std::move(corners.value());
  if (r.contains("path_keys")) {
    auto keys = integer("path_keys", 0, kMaxMorphPathKeys);
    if (!keys) return keys.error();
    auto off = rd.f32s("path_offsets", *keys > 0, TINYGLTF_TYPE_VEC3);
    if (!off) return off.error();
    if (off->size() != 3 * nu * std::size_t(*keys))
      return make_error(X + ".path_offsets: " + str(off->size() / 3) + " offsets, " + str(*keys) + " keys x " +
                        str(nu) + " vertices expected");
    mm->path_keys = std::uint32_t(*keys);
    for (std::size_t i = 0; i < off->size(); i += 3)
      mm->path_offsets.push_back({double((*off)[i]), double((*off)[i + 1]), double((*off)[i + 2])});
  }
  mm->source_triangles = sp.mesh.triangles;
  auto similarity = [&](const char* name, Similarity& out, bool strict) -> Status {
    const auto al = r.find(name);
    if (al == r.end()) return {};
    const std::string where = X + "." + name;
    if (!al->is_object()) return make_error(where + ": not an object");
    const auto sc = al->find("scale");
    const auto rot = al->find("rotation");
    const auto tr = al->find("translation");
    if (sc != al->end() && sc->is_number()) out.scale = sc->get<double>();
    if (rot != al->end() && rot->is_array() && rot->size() == 9)
      for (std::size_t i = 0; i < 9; ++i)
        if ((*rot)[i].is_number()) out.rotation[i] = (*rot)[i].get<double>();
    if (tr != al->end() && tr->is_array() && tr->size() == 3)
      for (std::size_t i = 0; i < 3; ++i)
        if ((*tr)[i].is_number()) out.translation[i] = (*tr)[i].get<double>();
    bool ok = std::isfinite(out.scale) && out.scale > 0;
    for (double v : out.rotation) ok = ok && std::isfinite(v);
    for (double v : out.translation) ok = ok && std::isfinite(v);
    // A rotation: orthonormal rows, determinant +1 (to float precision).
    const auto& R = out.rotation;
    for (int i = 0; i < 3 && ok; ++i)
      for (int j = 0; j < 3 && ok; ++j) {
        double d = 0;
        for (int k = 0; k < 3; ++k) d += R[std::size_t(3 * i + k)] * R[std::size_t(3 * j + k)];
        ok = std::abs(d - (i == j ? 1.0 : 0.0)) < 1e-4;
      }
    const double det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) +
                       R[2] * (R[3] * R[7] - R[4] * R[6]);
    if (strict && (!ok || !(std::abs(det - 1) < 1e-4)))
      return make_error(where + ": not a similarity (finite scale > 0, a rotation, a finite translation)");
    return {};
  };
  if (auto s = similarity("alignment", mm->alignment, false); !s) return s.error();
  if (auto s = similarity("end_pose", mm->end_pose, true); !s) return s.error();
  if (auto s = check_morph(*mm, X.substr(0, X.size() - std::string(": extras.rtmesh.morph").size())); !s)
    return s.error();
  return std::shared_ptr<const MorphMesh>(std::move(mm));
}

}  // namespace rtm::gltf_io
