// The morph data model's own operations (asset/morph.h): validation, the
// normals at both ends, the t = 0 end as a baked mesh.
#include "rt_mesh/asset/morph.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "rt_mesh/core/mesh.h"
#include "rt_mesh/core/regular.h"
#include "rt_mesh/core/triangulation.h"

namespace rtm {
namespace {
constexpr double kTwoPi = 2 * std::numbers::pi;
std::string str(std::size_t v) { return std::to_string(v); }
}  // namespace

Vec3 Similarity::apply(Vec3 p) const {
  const auto& R = rotation;
  return {scale * (R[0] * p.x + R[1] * p.y + R[2] * p.z) + translation[0],
          scale * (R[3] * p.x + R[4] * p.y + R[5] * p.z) + translation[1],
          scale * (R[6] * p.x + R[7] * p.y + R[8] * p.z) + translation[2]};
}

Similarity Similarity::inverse() const {
  Similarity s;
  const auto& R = rotation;
  s.scale = 1 / scale;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s.rotation[std::size_t(3 * i + j)] = R[std::size_t(3 * j + i)];
  for (int i = 0; i < 3; ++i) {
    double v = 0;
    for (int j = 0; j < 3; ++j) v += s.rotation[std::size_t(3 * i + j)] * translation[std::size_t(j)];
    s.translation[std::size_t(i)] = -v / scale;
  }
  return s;
}

bool Similarity::identity() const {
  return *this == Similarity{};
}

Similarity similarity_at(const Similarity& s, double t) {
  if (t <= 0) return {};
  if (t >= 1) return s;
  // The rotation as a unit quaternion (w, x, y, z), then by t of its angle.
  const auto& R = s.rotation;
  double w, x, y, z;
  const double tr = R[0] + R[4] + R[8];
  if (tr > 0) {
    const double k = 2 * std::sqrt(tr + 1);
    w = k / 4, x = (R[7] - R[5]) / k, y = (R[2] - R[6]) / k, z = (R[3] - R[1]) / k;
  } else if (R[0] > R[4] && R[0] > R[8]) {
    const double k = 2 * std::sqrt(1 + R[0] - R[4] - R[8]);
    w = (R[7] - R[5]) / k, x = k / 4, y = (R[1] + R[3]) / k, z = (R[2] + R[6]) / k;
  } else if (R[4] > R[8]) {
    const double k = 2 * std::sqrt(1 + R[4] - R[0] - R[8]);
    w = (R[2] - R[6]) / k, x = (R[1] + R[3]) / k, y = k / 4, z = (R[5] + R[7]) / k;
  } else {
    const double k = 2 * std::sqrt(1 + R[8] - R[0] - R[4]);
    w = (R[3] - R[1]) / k, x = (R[2] + R[6]) / k, y = (R[5] + R[7]) / k, z = k / 4;
  }
  if (w < 0) w = -w, x = -x, y = -y, z = -z;  // the shorter way round
  const double half = std::acos(std::clamp(w, -1.0, 1.0)), sn = std::sin(half);
  Similarity out;
  if (sn > 1e-12) {
    const double ax = x / sn, ay = y / sn, az = z / sn, h = half * t;
    w = std::cos(h), x = ax * std::sin(h), y = ay * std::sin(h), z = az * std::sin(h);
    out.rotation = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
                    2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                    2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
  }
  out.scale = std::pow(s.scale, t);
  for (std::size_t i = 0; i < 3; ++i) out.translation[i] = t * s.translation[i];
  return out;
}

std::vector<Vec3> morph_vertex_normals(const MorphMesh& m, bool destination_end) {
  const std::size_t nu = m.position0.size();
  const std::vector<Vec3>& pos = destination_end ? m.position1 : m.position0;
  std::vector<Tri> tris = m.source_triangles;
  if (destination_end) {
    tris.clear();
    for (Tri t : m.destination_triangles) {
      for (auto& v : t) v = m.destination_vertex[v];
      tris.push_back(t);
    }
  }
  std::vector<Vec3> n = vertex_normals(pos, tris);
  std::vector<std::uint8_t> used(nu, 0);
  for (const Tri& t : tris)
    for (std::uint32_t v : t) used[v] = 1;
  // A vertex absent at this end sits on a vertex that is present (the
  // partner it starts or ends on): it takes that vertex's normal.
  std::map<std::array<double, 3>, std::uint32_t> at;
  for (std::uint32_t v = 0; v < nu; ++v)
    if (used[v]) at[{pos[v].x, pos[v].y, pos[v].z}] = v;
  for (std::uint32_t v = 0; v < nu; ++v) {
    if (used[v]) continue;
    const auto it = at.find({pos[v].x, pos[v].y, pos[v].z});
    if (it != at.end()) n[v] = n[it->second];
  }
  return n;
}

BakedMesh morph_source_baked(const MorphMesh& m) {
  BakedMesh b;
  std::map<Tri, std::uint32_t> chart_of;
  for (std::uint32_t c = 0; c < m.charts.size(); ++c) {
    const MorphChart& ch = m.charts[c];
    BakedChart bc;
    std::vector<std::pair<double, std::uint32_t>> rim;
    std::vector<std::uint8_t> on_rim(ch.vertices.size(), 0);
    for (std::uint32_t i : ch.boundary) on_rim[i] = 1;
    for (std::uint32_t i = 0; i < ch.vertices.size(); ++i) {
      const std::uint32_t u = ch.vertices[i];
      if (!(double(m.decide0[u]) >= double(m.threshold))) continue;
      if (on_rim[i]) {
        double a = std::atan2(double(ch.uv0[2 * i + 1]), double(ch.uv0[2 * i]));
        rim.push_back({a < 0 ? a + kTwoPi : a, std::uint32_t(bc.vertices.size())});
      }
      bc.vertices.push_back(u);
      bc.uv.push_back(ch.uv0[2 * i]), bc.uv.push_back(ch.uv0[2 * i + 1]);
      bc.weights.push_back(ch.weight0[i]);
    }
    std::sort(rim.begin(), rim.end());
    for (const auto& r : rim) bc.boundary.push_back(r.second);
    bc.method = "morph";
    for (const Tri& t : canonical_triangles(regular_triangulation(bc.uv, bc.weights, bc.vertices).triangles)) chart_of[t] = c;
    b.charts.push_back(std::move(bc));
  }
  const std::vector<Tri> canon = [&] {
    std::vector<Tri> out;
    for (Tri t : m.source_triangles) {
      const auto r = std::min_element(t.begin(), t.end()) - t.begin();
      std::rotate(t.begin(), t.begin() + r, t.end());
      out.push_back(t);
    }
    return out;
  }();
  for (const Tri& t : canon) {
    const auto it = chart_of.find(t);
    b.face_chart.push_back(it == chart_of.end() ? 0 : it->second);
  }
  b.corners = m.corners;
  return b;
}

Status check_morph(const MorphMesh& m, const std::string& where) {
  const std::size_t nu = m.position0.size();
  auto bad = [&](const std::string& what) { return make_error(where + ": morph: " + what); };
  if (m.position1.size() != nu || m.decide0.size() != nu || m.decide1.size() != nu)
    return bad("per-vertex arrays differ in size (" + str(nu) + " vertices)");
  if (m.source_vertices > nu) return bad("source_vertices " + str(m.source_vertices) + " > " + str(nu) + " vertices");
  if (!(m.negative_weight < m.threshold) || !std::isfinite(m.threshold) || !std::isfinite(m.negative_weight))
    return bad("negative_weight must be finite and below threshold");
  for (std::size_t i = 0; i < nu; ++i) {
    for (const Vec3& p : {m.position0[i], m.position1[i]})
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        return bad("vertex " + str(i) + ": position not finite");
    if (!std::isfinite(m.decide0[i]) || !std::isfinite(m.decide1[i]))
      return bad("vertex " + str(i) + ": w_min not finite");
  }
  for (std::size_t c = 0; c < m.charts.size(); ++c) {
    const MorphChart& ch = m.charts[c];
    const std::size_t n = ch.vertices.size();
    const std::string w = "chart " + str(c) + ": ";
    if (ch.uv0.size() != 2 * n || ch.uv1.size() != 2 * n || ch.weight0.size() != n || ch.weight1.size() != n)
      return bad(w + "uv/weight arrays do not match its " + str(n) + " vertices");
    for (std::uint32_t v : ch.vertices)
      if (v >= nu) return bad(w + "vertex " + str(v) + " out of range (" + str(nu) + " vertices)");
    for (std::uint32_t k : ch.boundary)
      if (k >= n) return bad(w + "boundary index " + str(k) + " out of range (" + str(n) + " chart vertices)");
    for (const auto* arr : {&ch.uv0, &ch.uv1, &ch.weight0, &ch.weight1})
      for (float f : *arr)
        if (!std::isfinite(f)) return bad(w + "uv or weight not finite");
    for (std::uint32_t k : ch.boundary)
      for (const auto* arr : {&ch.uv0, &ch.uv1})
        if (std::abs(std::hypot(double((*arr)[2 * k]), double((*arr)[2 * k + 1])) - 1.0) > 1e-5)
          return bad(w + "boundary vertex " + str(ch.vertices[k]) + " is not on the unit circle");
  }
  for (const Tri& t : m.source_triangles)
    for (std::uint32_t v : t)
      if (v >= m.source_vertices) return bad("source triangle vertex " + str(v) + " out of range");
  for (std::uint32_t v : m.destination_vertex)
    if (v >= nu) return bad("destination_vertex " + str(v) + " out of range (" + str(nu) + " vertices)");
  for (const Tri& t : m.destination_triangles)
    for (std::uint32_t v : t)
      if (v >= m.destination_vertex.size())
        return bad("destination triangle vertex " + str(v) + " out of range (" + str(m.destination_vertex.size()) +
                   " destination vertices)");
  for (const Tri& t : m.source_input_triangles)
    for (std::uint32_t v : t)
      if (v >= m.source_vertices) return bad("source input triangle vertex " + str(v) + " out of range");
  for (const Tri& t : m.destination_input_triangles)
    for (std::uint32_t v : t)
      if (v >= m.destination_vertex.size())
        return bad("destination input triangle vertex " + str(v) + " out of range (" +
                   str(m.destination_vertex.size()) + " destination vertices)");
  for (std::uint32_t v : m.corners)
    if (v >= nu) return bad("corner " + str(v) + " out of range");
  if (m.path_keys > kMaxMorphPathKeys)
    return bad("path_keys " + str(m.path_keys) + " > " + str(kMaxMorphPathKeys));
  if (m.path_offsets.size() != std::size_t(m.path_keys) * nu)
    return bad("path_offsets has " + str(m.path_offsets.size()) + " entries, " + str(m.path_keys) + " keys x " +
               str(nu) + " vertices expected");
  for (std::size_t i = 0; i < m.path_offsets.size(); ++i) {
    const Vec3 p = m.path_offsets[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      return bad("path key " + str(i / std::max<std::size_t>(nu, 1)) + ", vertex " + str(i % std::max<std::size_t>(nu, 1)) +
                 ": offset not finite");
  }
  return {};
}

double morph_path_weight(std::uint32_t keys, std::uint32_t k, double t) {
  if (keys == 0 || k >= keys) return 0;
  return std::max(0.0, 1.0 - std::abs(t * double(keys + 1) - double(k + 1)));
}

std::vector<Vec3> morph_positions(const MorphMesh& m, double t) {
  std::vector<Vec3> out(m.position0.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    const Vec3 a = m.position0[i], b = m.position1[i];
    out[i] = {(1 - t) * a.x + t * b.x, (1 - t) * a.y + t * b.y, (1 - t) * a.z + t * b.z};
  }
  if (m.path_offsets.size() == std::size_t(m.path_keys) * out.size())
    for (std::uint32_t k = 0; k < m.path_keys; ++k) {
      const double w = morph_path_weight(m.path_keys, k, t);
      if (w == 0) continue;
      const Vec3* o = m.path_offsets.data() + std::size_t(k) * out.size();
      for (std::size_t i = 0; i < out.size(); ++i) out[i].x += w * o[i].x, out[i].y += w * o[i].y, out[i].z += w * o[i].z;
    }
  if (!m.end_pose.identity()) {
    const Similarity s = similarity_at(m.end_pose, t);
    for (Vec3& p : out) p = s.apply(p);
  }
  return out;
}

}  // namespace rtm
