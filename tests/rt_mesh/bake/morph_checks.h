// Checks shared by the morph tests (morph_test.cpp, morph_handles_test.cpp):
// closed manifold at every t, the ends as the inputs, the test meshes.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/asset/obj.h"
#include "rt_mesh/core/mesh.h"
#include "rt_mesh/core/triangulation.h"
#include "rt_mesh/runtime/morph_eval.h"

namespace morph_checks {

inline const std::filesystem::path kData = RTMESH_DATA_DIR;
inline const std::filesystem::path kTestData = RTMESH_TEST_DATA_DIR;

inline rtm::Mesh compact(const rtm::Mesh& in) { return rtm::drop_unused_vertices(in); }

/// Edge-manifold and watertight: every undirected edge in exactly two
/// triangles, used once in each direction; no triangle twice; none degenerate.
inline ::testing::AssertionResult closed_manifold(const std::vector<rtm::Tri>& tris) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  std::set<std::array<std::uint32_t, 3>> faces;
  for (const rtm::Tri& t : tris) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return ::testing::AssertionFailure() << "degenerate triangle";
    std::array<std::uint32_t, 3> s = t;
    std::sort(s.begin(), s.end());
    if (!faces.insert(s).second)
      return ::testing::AssertionFailure() << "triangle (" << s[0] << "," << s[1] << "," << s[2] << ") twice";
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  }
  for (const auto& [e, n] : directed) {
    if (n != 1) return ::testing::AssertionFailure() << "directed edge " << e.first << "->" << e.second << " " << n << "x";
    if (!directed.count({e.second, e.first}))
      return ::testing::AssertionFailure() << "edge " << e.first << "-" << e.second << " on a boundary (crack)";
  }
  return ::testing::AssertionSuccess();
}

/// At t = 0, 0.05, ..., 1: a closed manifold whose used vertices have Euler
/// characteristic `euler` (2 - 2 genus).
inline ::testing::AssertionResult holds_at_every_t(const rtm::MorphMesh& m, long euler) {
  for (int k = 0; k <= 20; ++k) {
    const double t = k / 20.0;
    const std::vector<rtm::Tri> tris = rtm::morph_triangles(m, t);
    if (auto r = closed_manifold(tris); !r) return r << " at t = " << t;
    std::set<std::uint32_t> used;
    for (const auto& f : tris) used.insert(f.begin(), f.end());
    if (long(used.size()) - long(tris.size()) / 2 != euler)
      return ::testing::AssertionFailure() << "Euler characteristic " << long(used.size()) - long(tris.size()) / 2
                                           << ", not " << euler << ", at t = " << t;
  }
  return ::testing::AssertionSuccess();
}

/// t = 0 draws the source's own triangles and t = 1 the destination's (through
/// destination_vertex), exactly as given, whatever the bake refined.
inline ::testing::AssertionResult ends_are_inputs(const rtm::MorphMesh& m, const rtm::Mesh& src, const rtm::Mesh& dst) {
  if (const auto c = rtm::compare_triangles(src.triangles, rtm::morph_triangles(m, 0.0)); !c.exact())
    return ::testing::AssertionFailure() << "t = 0: " << c.missing << " missing, " << c.extra << " extra triangles";
  std::vector<rtm::Tri> dref;
  for (rtm::Tri t : dst.triangles) {
    for (auto& v : t) v = m.destination_vertex[v];
    dref.push_back(t);
  }
  if (const auto c = rtm::compare_triangles(dref, rtm::morph_triangles(m, 1.0)); !c.exact())
    return ::testing::AssertionFailure() << "t = 1: " << c.missing << " missing, " << c.extra << " extra triangles";
  return ::testing::AssertionSuccess();
}

/// Triangles of the end's regular triangulation (the refined input).
inline std::size_t regular_end_triangles(const rtm::MorphMesh& m, double t) {
  return rtm::morph_triangles(m, t, nullptr, nullptr, rtm::MorphEndTriangles::regular).size();
}

/// `m` turned by a random rotation and scaled by a random factor in [0.5, 2].
inline rtm::Mesh rotated_scaled(const rtm::Mesh& m, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> u(std::log(0.5), std::log(2.0));
  double q[4] = {n(rng), n(rng), n(rng), n(rng)};
  const double len = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (double& c : q) c /= len;
  const double w = q[0], x = q[1], y = q[2], z = q[3], s = std::exp(u(rng));
  const double R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
                       2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                       2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
  rtm::Mesh out = m;
  for (rtm::Vec3& p : out.positions) {
    const rtm::Vec3 a = p;
    p = {s * (R[0] * a.x + R[1] * a.y + R[2] * a.z), s * (R[3] * a.x + R[4] * a.y + R[5] * a.z),
         s * (R[6] * a.x + R[7] * a.y + R[8] * a.z)};
  }
  return out;
}

/// A closed test mesh by name (tests/data/meshes), one primitive welded.
inline rtm::Mesh closed_input(const std::string& name) {
  auto mesh = rtm::load_single_mesh(kData / name);
  EXPECT_TRUE(mesh) << (mesh ? "" : mesh.error().message);
  return mesh ? std::move(mesh.value()) : rtm::Mesh{};
}

/// A mesh m morphed onto (a turned copy of) itself: the mean |p1 - p0| over
/// its vertices in the aligned pose, per its size (0 for the identity).
inline double self_morph_error(const rtm::Mesh& m, const rtm::MorphMesh& mm) {
  double size = 0, e = 0;
  for (const auto& p : m.positions) size = std::max(size, rtm::distance(p, m.positions[0]));
  for (std::uint32_t v = 0; v < m.positions.size(); ++v) e += rtm::distance(mm.position0[v], mm.position1[v]);
  return e / double(m.positions.size()) / size;
}

}  // namespace morph_checks
