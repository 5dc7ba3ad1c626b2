// Morphing meshes of genus >= 1 (issue 16): the torus knot and tori, chains
// of tori (genus 2 and 3) and the skull; both meshes are cut open along their
// handle loops and laid out on the same template. Every t is a closed
// manifold of the right genus and the ends are the inputs.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <tuple>
#include <vector>

#include "rt_mesh/bake/morph/morph_bake.h"
#include "rt_mesh/runtime/morph_eval.h"
#include "morph_checks.h"

namespace {

using namespace morph_checks;

/// A torus of nu x nv quads (ring radius R, tube radius r), outward faces.
rtm::Mesh torus_mesh(double R, double r, int nu, int nv, rtm::Vec3 offset = {}) {
  rtm::Mesh torus;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * M_PI * i / nu, v = 2 * M_PI * j / nv;
      torus.positions.push_back({offset.x + (R + r * std::cos(v)) * std::cos(u), offset.y + r * std::sin(v),
                                 offset.z + (R + r * std::cos(v)) * std::sin(u)});
    }
  auto id = [&](int i, int j) { return std::uint32_t(((i + nu) % nu) * nv + (j + nv) % nv); };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      torus.triangles.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
      torus.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i + 1, j)});
    }
  return torus;
}

// Genus 1 (issue 16.3): the torus knot onto a torus of the same tube radius
// (the knot's 12-vertex rings span 12 units: radius 6). Both are cut open
// along a meridian and a longitude; the layout is the 3 x 4 torus grid with
// its diagonals, 24 charts; every t is a closed manifold of genus 1.
TEST(MorphHandles, TorusKnotToTorus) {
  const rtm::Mesh knot = closed_input("torusknot.gltf"), torus = torus_mesh(20, 6, 48, 12);
  ASSERT_FALSE(knot.positions.empty());
  // Both ways, the torus turned and scaled (no pose enters the layout), and
  // a coarser torus of other proportions.
  const std::vector<std::pair<rtm::Mesh, rtm::Mesh>> cases = {
      {knot, torus}, {torus, knot}, {knot, rotated_scaled(torus, 3)}, {torus_mesh(1, 0.5, 30, 10), knot}};
  for (std::size_t c = 0; c < cases.size(); ++c) {
    SCOPED_TRACE("case " + std::to_string(c));
    const auto& [src, dst] = cases[c];
    rtm::MorphBakeReport report;
    rtm::AutoPairsReport used;
    const auto t0 = std::chrono::steady_clock::now();
    auto morph = rtm::morph_bake_auto(src, dst, 6, {}, &report, &used);
    ASSERT_TRUE(morph) << morph.error().message;
    RecordProperty("seconds_" + std::to_string(c),
                   std::to_string(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()));
    const rtm::MorphMesh& m = *morph;
    EXPECT_EQ(report.layout, rtm::MorphLayout::traced);
    EXPECT_EQ(m.charts.size(), 24u) << "the faces of the 3 x 4 torus grid with diagonals";
    for (std::size_t v = 0; v < src.positions.size(); ++v) {
      ASSERT_EQ(m.position0[v].x, src.positions[v].x) << v;
      ASSERT_EQ(m.position0[v].y, src.positions[v].y) << v;
    }
    EXPECT_TRUE(holds_at_every_t(m, 0)) << "a torus";
    // The ends: the refined source and destination by their regular
    // triangulations, drawn as the inputs.
    EXPECT_EQ(regular_end_triangles(m, 0.0), 2 * m.source_vertices);
    EXPECT_EQ(regular_end_triangles(m, 1.0), 2 * m.destination_vertex.size());
    EXPECT_TRUE(ends_are_inputs(m, src, dst));
  }
  // Pairs are not taken for genus 1 (the handle loops place the points).
  auto p = rtm::morph_bake(knot, torus, rtm::spread_pairs(knot, torus, 6));
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message.find("give no pairs"), std::string::npos) << p.error().message;
}

// Tori side by side along x, each joined to the next by a tube between the
// hole left by the four quads around its outermost vertex on the +x side and
// the same hole on the next one's -x side: genus = the number of tori.
struct TorusSpec {
  double R, r;
  int nu, nv;
};
rtm::Mesh tori_chain(const std::vector<TorusSpec>& specs, double gap, int tube_rings = 2) {
  rtm::Mesh out;
  std::vector<std::array<std::vector<std::uint32_t>, 2>> holes(specs.size());  // -x, +x rings
  double x = 0;
  for (std::size_t k = 0; k < specs.size(); ++k) {
    const TorusSpec& s = specs[k];
    if (k > 0) x += specs[k - 1].R + specs[k - 1].r + gap + s.R + s.r;
    rtm::Mesh t = torus_mesh(s.R, s.r, s.nu, s.nv, {x, 0, 0});
    auto id = [&](int i, int j) { return std::uint32_t(((i + s.nu) % s.nu) * s.nv + (j + s.nv) % s.nv); };
    std::set<std::size_t> drop;
    for (int side = 0; side < 2; ++side) {
      if ((side == 0 && k == 0) || (side == 1 && k + 1 == specs.size())) continue;
      const int i0 = side == 1 ? 0 : s.nu / 2;  // u = 0 faces +x, u = pi faces -x
      for (int i : {i0 - 1, i0})
        for (int j : {-1, 0}) {
          const std::size_t q = std::size_t(((i + s.nu) % s.nu) * s.nv + (j + s.nv) % s.nv);
          drop.insert(2 * q), drop.insert(2 * q + 1);
        }
      const int ring[8][2] = {{-1, -1}, {0, -1}, {1, -1}, {1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}};
      for (const auto& d : ring) holes[k][side].push_back(std::uint32_t(out.positions.size()) + id(i0 + d[0], d[1]));
    }
    const auto off = std::uint32_t(out.positions.size());
    out.positions.insert(out.positions.end(), t.positions.begin(), t.positions.end());
    for (std::size_t f = 0; f < t.triangles.size(); ++f)
      if (!drop.count(f)) out.triangles.push_back({t.triangles[f][0] + off, t.triangles[f][1] + off, t.triangles[f][2] + off});
  }
  std::set<std::pair<std::uint32_t, std::uint32_t>> half;
  for (const auto& f : out.triangles)
    for (int e = 0; e < 3; ++e) half.insert({f[e], f[(e + 1) % 3]});
  for (std::size_t k = 0; k + 1 < specs.size(); ++k) {
    // Both rings in angle order round the x axis, matched by rank.
    auto sorted = [&](std::vector<std::uint32_t> r) {
      rtm::Vec3 c{};
      for (std::uint32_t v : r) c = c + out.positions[v];
      c = c * (1.0 / double(r.size()));
      std::sort(r.begin(), r.end(), [&](std::uint32_t a, std::uint32_t b) {
        return std::atan2(out.positions[a].y - c.y, out.positions[a].z - c.z) <
               std::atan2(out.positions[b].y - c.y, out.positions[b].z - c.z);
      });
      return r;
    };
    std::vector<std::vector<std::uint32_t>> rings{sorted(holes[k][1])};
    const std::vector<std::uint32_t> last = sorted(holes[k + 1][0]);
    for (int m = 1; m <= tube_rings; ++m) {
      const double f = double(m) / (tube_rings + 1);
      std::vector<std::uint32_t> r;
      for (std::size_t q = 0; q < last.size(); ++q) {
        r.push_back(std::uint32_t(out.positions.size()));
        out.positions.push_back(out.positions[rings[0][q]] * (1 - f) + out.positions[last[q]] * f);
      }
      rings.push_back(r);
    }
    rings.push_back(last);
    if (!half.count({rings[0][0], rings[0][1]}))
      for (auto& r : rings) std::reverse(r.begin(), r.end());
    const std::size_t n = last.size();
    for (std::size_t m = 0; m + 1 < rings.size(); ++m)
      for (std::size_t q = 0; q < n; ++q) {
        const auto &P = rings[m], &Q = rings[m + 1];
        out.triangles.push_back({P[(q + 1) % n], P[q], Q[q]});
        out.triangles.push_back({P[(q + 1) % n], Q[q], Q[(q + 1) % n]});
      }
  }
  return compact(out);
}

// Genus 2 (issue 16.3): chains of tori of other sizes and resolutions,
// cut open along meridians, longitudes and connectors into one disk; every
// t is a closed manifold of the same genus.
TEST(MorphHandles, ChainsOfToriOfEqualGenus) {
  const rtm::Mesh two = tori_chain({{1, 0.35, 24, 12}, {1, 0.35, 24, 12}}, 0.4);
  const rtm::Mesh other = tori_chain({{1.3, 0.5, 30, 12}, {0.8, 0.3, 20, 10}}, 0.6, 3);
  // Two pairs that bake today (43 s under ASan with a finer third); the
  // campaign, MorphHandles.CampaignOverChainsOfTori, has those that do not
  // yet (other -> two, genus 3).
  const std::vector<std::tuple<rtm::Mesh, rtm::Mesh, long>> cases = {{two, other, 2}, {two, rotated_scaled(other, 5), 2}};
  for (std::size_t c = 0; c < cases.size(); ++c) {
    SCOPED_TRACE("case " + std::to_string(c));
    const auto& [src, dst, genus] = cases[c];
    ASSERT_TRUE(rtm::check_morph_pair(src, dst)) << rtm::check_morph_pair(src, dst).error().message;
    rtm::MorphBakeReport report;
    const auto t0 = std::chrono::steady_clock::now();
    auto morph = rtm::morph_bake_auto(src, dst, 6, {}, &report);
    ASSERT_TRUE(morph) << morph.error().message;
    RecordProperty("seconds_" + std::to_string(c),
                   std::to_string(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()));
    const rtm::MorphMesh& m = *morph;
    EXPECT_EQ(report.layout, rtm::MorphLayout::traced);
    EXPECT_EQ(m.charts.size(), std::size_t(9 * (6 * genus - 2)) + 2 * report.steiner_points)
        << "the template's triangles, each Steiner point splitting one into three";
    for (std::size_t v = 0; v < src.positions.size(); ++v) ASSERT_EQ(m.position0[v].x, src.positions[v].x) << v;
    EXPECT_TRUE(holds_at_every_t(m, 2 - 2 * genus));
    EXPECT_EQ(regular_end_triangles(m, 0.0), 2 * (m.source_vertices + 2 * genus - 2));
    EXPECT_EQ(regular_end_triangles(m, 1.0), 2 * (m.destination_vertex.size() + 2 * genus - 2));
    EXPECT_TRUE(ends_are_inputs(m, src, dst));
  }
}

// A real genus-2 mesh: a chain of two tori onto the skull (the template's
// 90 charts; a chart whose map failed would be split by a Steiner point, two
// more charts each); the morph holds at every t. The skull onto a turned copy
// of itself, which needs those splits, is in the campaign below (7 s).
TEST(MorphHandles, ChainOfToriOntoTheSkull) {
  const rtm::Mesh two = tori_chain({{1, 0.35, 24, 12}, {1, 0.35, 24, 12}}, 0.4), skull = closed_input("skull_lowres.obj");
  rtm::MorphBakeReport report;
  auto morph = rtm::morph_bake_auto(two, skull, 6, {}, &report);
  ASSERT_TRUE(morph) << morph.error().message;
  const rtm::MorphMesh& m = *morph;
  EXPECT_EQ(m.charts.size(), 90 + 2 * report.steiner_points) << "the template's triangles, each Steiner point splitting one into three";
  EXPECT_TRUE(holds_at_every_t(m, -2));
  EXPECT_EQ(regular_end_triangles(m, 0.0), 2 * (m.source_vertices + 2));
  EXPECT_EQ(regular_end_triangles(m, 1.0), 2 * (m.destination_vertex.size() + 2));
  EXPECT_TRUE(ends_are_inputs(m, two, skull));
  RecordProperty("steiner_points", std::to_string(report.steiner_points));
  RecordProperty("union_vertices", std::to_string(m.position0.size()));
}

// Every ordered pair of a few chains of tori of genus 2 and 3, and the skull
// (outside CI: RTMESH_GENUS_CAMPAIGN=1): each must bake; prints the time or
// the failure.
TEST(MorphHandles, CampaignOverChainsOfTori) {
  if (!std::getenv("RTMESH_GENUS_CAMPAIGN")) GTEST_SKIP() << "set RTMESH_GENUS_CAMPAIGN=1 (about 6 minutes)";
  const rtm::Mesh two = tori_chain({{1, 0.35, 24, 12}, {1, 0.35, 24, 12}}, 0.4);
  const rtm::Mesh other = tori_chain({{1.3, 0.5, 30, 12}, {0.8, 0.3, 20, 10}}, 0.6, 3);
  const rtm::Mesh three = tori_chain({{1, 0.4, 24, 12}, {0.8, 0.3, 20, 10}, {1, 0.4, 24, 12}}, 0.5);
  const rtm::Mesh three_b = tori_chain({{1.2, 0.45, 26, 12}, {1.2, 0.45, 26, 12}, {0.7, 0.3, 20, 10}}, 0.3);
  const rtm::Mesh two_fine = tori_chain({{1, 0.35, 48, 24}, {1, 0.35, 48, 24}}, 0.4);
  const rtm::Mesh other_fine = tori_chain({{1.3, 0.5, 60, 24}, {0.8, 0.3, 40, 20}}, 0.6, 3);
  const rtm::Mesh skull = closed_input("skull_lowres.obj");
  const std::vector<std::pair<rtm::Mesh, rtm::Mesh>> cases = {
      {two, other}, {other, two}, {two, rotated_scaled(other, 5)}, {three, three_b}, {three_b, three},
      {two_fine, other_fine}, {other_fine, two_fine}, {two, other_fine}, {other, two_fine}, {two, two}, {other, other},
      // A real genus-2 mesh: the skull, from and to a chain, and onto a turned copy of itself.
      {two, skull}, {skull, two}, {skull, rotated_scaled(skull, 5)}, {two, rotated_scaled(two, 4)}};
  if (const char* dir = std::getenv("RTMESH_GENUS_OBJ_DIR")) {  // for rtmesh morph-bake and morph_strip
    ASSERT_TRUE(rtm::save_obj(std::filesystem::path(dir) / "tori2.obj", two));
    ASSERT_TRUE(rtm::save_obj(std::filesystem::path(dir) / "tori2_other.obj", other));
  }
  std::size_t baked = 0;
  for (std::size_t c = 0; c < cases.size(); ++c) {
    const auto t0 = std::chrono::steady_clock::now();
    auto morph = rtm::morph_bake_auto(cases[c].first, cases[c].second, 6);
    std::printf("case %zu: %s %.2f s", c, morph ? "ok" : morph.error().message.c_str(),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    if (morph) {
      std::printf(", %zu union vertices", morph->position0.size());
      if (cases[c].first.triangles == cases[c].second.triangles)  // a mesh onto (a turned copy of) itself
        std::printf(", self-morph error %.4f", self_morph_error(cases[c].first, *morph));
    }
    std::printf("\n");
    baked += morph ? 1 : 0;
  }
  EXPECT_EQ(baked, cases.size());
}

TEST(MorphHandles, UnequalGenusIsRefusedInOneLine) {
  const rtm::Mesh two = tori_chain({{1, 0.35, 24, 12}, {1, 0.35, 24, 12}}, 0.4), torus = torus_mesh(1, 0.35, 24, 12);
  auto m = rtm::morph_bake_auto(two, torus, 6);
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find("genus 2"), std::string::npos) << m.error().message;
  EXPECT_EQ(m.error().message.find('\n'), std::string::npos);
  // Unequal genus is refused before any layout is tried.
  const rtm::Mesh sphere = closed_input("spot.obj");
  auto u = rtm::morph_bake_auto(sphere, torus, 6);
  ASSERT_FALSE(u);
  EXPECT_NE(u.error().message.find("genus 0"), std::string::npos) << u.error().message;
}

}  // namespace
