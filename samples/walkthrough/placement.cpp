// walkthrough/placement.cpp — node and object placement (placement.h).
#include "placement.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

namespace walkthrough {

using namespace rtm;

glm::dvec3 dv(Vec3 p) { return {p.x, p.y, p.z}; }


std::vector<NodePlacement> node_placements(const Asset& a) {
  std::vector<NodePlacement> out;
  std::vector<std::uint8_t> seen(a.primitives.size(), 0);
  for (const MeshInstance& node : a.graph.instances)
    for (std::size_t i = 0; i < a.primitives.size(); ++i)
      if (a.primitives[i].source.gltf_mesh == node.mesh) {
        glm::dmat4 w;
        for (int c = 0; c < 4; ++c)
          for (int r = 0; r < 4; ++r) w[c][r] = double(node.world[c * 4 + r]);
        out.push_back({i, w}), seen[i] = 1;
      }
  for (std::size_t i = 0; i < a.primitives.size(); ++i)
    if (!seen[i]) out.push_back({i, glm::dmat4(1.0)});
  return out;
}

glm::dvec3 node_point(const glm::dmat4& w, Vec3 q) { return glm::dvec3(w * glm::dvec4(dv(q), 1.0)); }

// Bounding sphere (box center) of every position an asset can show, as its nodes place them.
void asset_bounds(const Asset& a, glm::dvec3& center, double& radius) {
  glm::dvec3 lo(INFINITY), hi(-INFINITY);
  const std::vector<NodePlacement> nodes = node_placements(a);
  auto each = [&](auto&& f) {
    for (const NodePlacement& n : nodes) {
      const AssetPrimitive& p = a.primitives[n.primitive];
      for (Vec3 q : p.source.mesh.positions) f(node_point(n.world, q));
      if (p.morph)
        for (Vec3 q : p.morph->position1) f(node_point(n.world, q));
    }
  };
  each([&](glm::dvec3 q) { lo = glm::min(lo, q), hi = glm::max(hi, q); });
  center = (lo + hi) * 0.5;
  radius = 0;
  each([&](glm::dvec3 q) { radius = std::max(radius, glm::length(q - center)); });
}

// Places a primitive in the world: through its node's matrix, recentred,
// scaled to the object's radius, turned about +y by yaw, moved to its
// position (positions and morph ends).
AssetPrimitive placed(AssetPrimitive p, glm::dvec3 center, double scale, const ObjectSpec& s, const glm::dmat4& node) {
  const double yaw = glm::radians(double(s.yaw_degrees)), c = std::cos(yaw), sn = std::sin(yaw);
  // Lengths scale by the node's largest axis scale times the object's.
  const double node_scale = std::max({glm::length(glm::dvec3(node[0])), glm::length(glm::dvec3(node[1])),
                                      glm::length(glm::dvec3(node[2]))});
  auto xf = [&](Vec3& q) {
    glm::dvec3 v = (node_point(node, q) - center) * scale;
    v.y *= double(s.squash_y);
    q.x = c * v.x + sn * v.z + s.position.x;
    q.y = v.y + s.position.y;
    q.z = -sn * v.x + c * v.z + s.position.z;
  };
  for (Vec3& q : p.source.mesh.positions) xf(q);
  // The asset's own normals go through the inverse transpose of the linear part.
  if (p.source.normals.size() == 3 * p.source.mesh.positions.size()) {
    const glm::dmat3 yaw_m(c, 0, -sn, 0, 1, 0, sn, 0, c);  // columns
    const glm::dmat3 squash(1, 0, 0, 0, double(s.squash_y), 0, 0, 0, 1);
    const glm::dmat3 nm = glm::transpose(glm::inverse(yaw_m * squash * glm::dmat3(node)));
    for (std::size_t v = 0; v < p.source.mesh.positions.size(); ++v) {
      float* n = &p.source.normals[3 * v];
      const glm::dvec3 t = nm * glm::dvec3(n[0], n[1], n[2]);
      const double len = glm::length(t);
      if (len > 1e-12) n[0] = float(t.x / len), n[1] = float(t.y / len), n[2] = float(t.z / len);
    }
  }
  // Removal errors are lengths: they scale with the object (the largest float stays "never removed").
  for (float& e : p.baked.lod_error)
    if (e < std::numeric_limits<float>::max()) e = float(double(e) * scale * node_scale);
  if (p.morph) {
    auto m = std::make_shared<MorphMesh>(*p.morph);
    for (Vec3& q : m->position0) xf(q);
    // The node transform is not a similarity in general: the end pose goes
    // into the destination end (exact ends, a linear blend between them).
    for (Vec3& q : m->position1) q = m->end_pose.apply(q), xf(q);
    // Path offsets are vectors in the blend's frame at their key: through the
    // end pose's linear part there and the placement's.
    const std::size_t n = m->position0.size();
    Vec3 zero{0, 0, 0};
    xf(zero);
    for (std::uint32_t k = 0; k < m->path_keys && m->path_offsets.size() == m->path_keys * n; ++k) {
      Similarity at = similarity_at(m->end_pose, double(k + 1) / double(m->path_keys + 1));
      at.translation = {0, 0, 0};
      for (std::size_t v = 0; v < n; ++v) {
        Vec3& o = m->path_offsets[k * n + v];
        o = at.apply(o), xf(o);
        o = {o.x - zero.x, o.y - zero.y, o.z - zero.z};
      }
    }
    m->end_pose = {};
    p.morph = std::move(m);
  }
  return p;
}

}  // namespace walkthrough
