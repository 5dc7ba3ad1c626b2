// Shared test helpers: an icosphere, a camera, pixel checks.
#pragma once

#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "engine/render/pipeline.h"
#include "engine/render/renderer.h"
#include "engine/render/target.h"

namespace rtm::engine::test {

struct Mesh {
  std::vector<MeshVertex> vertices;
  std::vector<uint32_t> indices;
};

/// Unit icosphere (icosahedron subdivided `levels` times), outward CCW
/// triangles, smooth normals, chart id = octant of the vertex. The morph
/// target is the sphere squashed to an ellipsoid.
inline Mesh icosphere(int levels) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  std::vector<glm::vec3> p = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                              {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& v : p) v = glm::normalize(v);
  std::vector<uint32_t> tri = {0, 11, 5, 0, 5,  1, 0, 1, 7, 0, 7,  10, 0, 10, 11, 1, 5, 9, 5, 11,
                               4, 11, 10, 2, 10, 7, 6, 7, 1, 8,  3, 9,  4, 3,  4, 2, 3, 2, 6, 3,
                               6, 8,  3, 8, 9, 4, 9, 5, 2, 4,  11, 6, 2,  10, 8, 6, 7, 9, 8, 1};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      p.push_back(glm::normalize(p[a] + p[b]));
      return mid[key] = static_cast<uint32_t>(p.size() - 1);
    };
    std::vector<uint32_t> next;
    for (std::size_t i = 0; i < tri.size(); i += 3) {
      uint32_t a = tri[i], b = tri[i + 1], c = tri[i + 2];
      uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      next.insert(next.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
    }
    tri = std::move(next);
  }
  Mesh m;
  for (const auto& v : p) {
    MeshVertex mv;
    mv.position = v;
    mv.target = v * glm::vec3(1.3f, 0.6f, 1.0f);
    mv.normal = v;
    mv.target_normal = glm::normalize(v / glm::vec3(1.3f, 0.6f, 1.0f));
    mv.chart = (v.x > 0 ? 1u : 0u) | (v.y > 0 ? 2u : 0u) | (v.z > 0 ? 4u : 0u);
    m.vertices.push_back(mv);
  }
  m.indices = std::move(tri);
  return m;
}

/// Camera on +z looking at the origin, 45 degree field of view.
inline glm::mat4 front_camera(float aspect = 1.0f, float distance = 3.0f) {
  return view_projection({0.0f, 0.0f, distance}, {0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, glm::radians(45.0f),
                         aspect, 0.1f, 100.0f);
}

inline std::array<uint8_t, 4> to_rgba8(const glm::vec4& c) {
  auto q = [](float f) { return static_cast<uint8_t>(std::lround(std::fmin(std::fmax(f, 0.0f), 1.0f) * 255.0f)); };
  return {q(c.r), q(c.g), q(c.b), q(c.a)};
}

inline bool near_color(const std::array<uint8_t, 4>& a, const std::array<uint8_t, 4>& b, int tol = 1) {
  for (int i = 0; i < 4; ++i)
    if (std::abs(int(a[i]) - int(b[i])) > tol) return false;
  return true;
}

inline int luminance(const std::array<uint8_t, 4>& p) { return int(p[0]) + int(p[1]) + int(p[2]); }

inline std::string output_path(const std::string& name) { return std::string(RTMESH_TEST_OUTPUT_DIR) + "/" + name; }

}  // namespace rtm::engine::test
