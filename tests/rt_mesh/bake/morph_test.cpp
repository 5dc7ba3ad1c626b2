// Morphing between meshes of different connectivity (issue 5, paper §V.A).
//
// For each committed pair (tests/data/morph/*.pairs.json): t = 0 rebuilds the
// source's triangles exactly and t = 1 the destination's through the vertex
// mapping; for t = 0, 0.05, ..., 1 the mesh is edge-manifold and watertight
// (every edge in exactly two triangles, no triangle twice), and every
// triangle is counter-clockwise in its chart's domain at t. The asset round
// trip gives the same triangles. A 2D morph of two disk triangulations is
// a valid triangulation of the disk at every t. Genus >= 1: morph_handles_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <set>
#include <tuple>

#include "rt_mesh/asset/file_io.h"
#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/asset/obj.h"
#include "rt_mesh/bake/morph/morph_bake.h"
#include "rt_mesh/cgal/mesh_metrics.h"
#include "rt_mesh/core/predicates.h"
#include "rt_mesh/core/regular.h"
#include "rt_mesh/core/self_intersection.h"
#include "rt_mesh/runtime/morph_eval.h"
#include "rt_mesh/runtime/rebuilder.h"
#include "rt_mesh/runtime/verify.h"
#include "morph_checks.h"

namespace {

using namespace morph_checks;

struct MorphCase {
  const char* source;
  const char* destination;
  const char* pairs;
};

void PrintTo(const MorphCase& c, std::ostream* os) { *os << c.source << "->" << c.destination; }

class MorphPairs : public ::testing::TestWithParam<MorphCase> {};

TEST_P(MorphPairs, ExactEndsManifoldEverywhereNoInversion) {
  const MorphCase& c = GetParam();
  auto a = rtm::load_obj(kData / c.source);
  auto b = rtm::load_obj(kData / c.destination);
  ASSERT_TRUE(a && b);
  const rtm::Mesh src = compact(*a), dst = compact(*b);
  auto pairs = rtm::load_pairs(kTestData / "morph" / c.pairs);
  ASSERT_TRUE(pairs) << pairs.error().message;
  rtm::MorphBakeReport report;
  auto morph = rtm::morph_bake(src, dst, *pairs, {}, &report);
  ASSERT_TRUE(morph) << morph.error().message;
  const rtm::MorphMesh& m = *morph;
  EXPECT_EQ(m.charts.size(), pairs->size());
  EXPECT_EQ(m.source_vertices, src.positions.size());
  EXPECT_GT(report.invalid_mappings + report.fade_ins, 0u) << "different vertex counts need invalid mappings or fade-ins";

  // t = 0: the source's triangles; t = 1: the destination's, mapped.
  EXPECT_TRUE(rtm::compare_triangles(src.triangles, rtm::morph_triangles(m, 0.0)).exact());
  std::vector<rtm::Tri> dref;
  for (rtm::Tri t : dst.triangles) {
    for (auto& v : t) v = m.destination_vertex[v];
    dref.push_back(t);
  }
  EXPECT_TRUE(rtm::compare_triangles(dref, rtm::morph_triangles(m, 1.0)).exact());
  // The destination's vertices map to distinct union vertices.
  std::set<std::uint32_t> reps(m.destination_vertex.begin(), m.destination_vertex.end());
  EXPECT_EQ(reps.size(), dst.positions.size());
  // Positions: the source at t = 0, the aligned destination at t = 1.
  for (std::size_t v = 0; v < src.positions.size(); ++v) EXPECT_EQ(m.position0[v].x, src.positions[v].x);
  for (std::size_t d = 0; d < dst.positions.size(); d += 97) {
    const rtm::Vec3 p = m.alignment.apply(dst.positions[d]), q = m.position1[m.destination_vertex[d]];
    EXPECT_NEAR(p.x, q.x, 1e-12) << d;
  }

  std::size_t total_dropped = 0;
  for (int k = 0; k <= 20; ++k) {
    const double t = k / 20.0;
    rtm::MorphFrameStats stats;
    const std::vector<rtm::Tri> tris = rtm::morph_triangles(m, t, &stats);
    total_dropped += stats.dropped;
    EXPECT_TRUE(closed_manifold(tris)) << "t = " << t;
    // Euler characteristic of the used vertices stays that of the input (2 for these genus-0 meshes).
    std::set<std::uint32_t> used;
    for (const auto& f : tris) used.insert(f.begin(), f.end());
    EXPECT_EQ(long(used.size()) - long(tris.size()) / 2, 2) << "t = " << t;
    // No triangle inverted in its chart's domain at t.
    std::vector<rtm::Vec2> uv;
    std::vector<double> w;
    std::vector<std::uint32_t> ids;
    std::size_t inverted = 0, counted = 0;
    for (std::size_t ch = 0; ch < m.charts.size(); ++ch) {
      rtm::morph_chart_points(m, ch, t, uv, w, ids);
      std::map<std::uint32_t, rtm::Vec2> at;
      for (std::size_t i = 0; i < ids.size(); ++i) at[ids[i]] = uv[i];
      for (const rtm::Tri& f : rtm::regular_triangulation(uv, w, ids).triangles) {
        ++counted;
        inverted += rtm::orientation(at[f[0]], at[f[1]], at[f[2]]) <= 0;
      }
    }
    EXPECT_EQ(inverted, 0u) << "t = " << t;
    EXPECT_GT(counted, 0u);
  }
  RecordProperty("union_vertices", int(m.position0.size()));
  RecordProperty("invalid_mappings", int(report.invalid_mappings));
  RecordProperty("fade_ins", int(report.fade_ins));
  RecordProperty("pocket_vertices_dropped", int(total_dropped));

  // Asset round trip: the stored float values give the same triangles.
  const auto dir = std::filesystem::temp_directory_path() / ("rtmesh_morph_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / "m.glb";
  ASSERT_TRUE(rtm::write_morph_asset(m, path));
  auto asset = rtm::load_asset(path);
  ASSERT_TRUE(asset) << asset.error().message;
  ASSERT_EQ(asset->primitives.size(), 1u);
  ASSERT_TRUE(asset->primitives[0].morph);
  const rtm::MorphMesh& l = *asset->primitives[0].morph;
  for (double t : {0.0, 0.3, 0.5, 1.0})
    EXPECT_TRUE(rtm::compare_triangles(rtm::morph_triangles(m, t), rtm::morph_triangles(l, t)).exact()) << t;
  // The t = 0 end is an ordinary baked asset: its charts rebuild the source.
  const rtm::VerifyReport r = rtm::verify_charts(asset->primitives[0].baked.charts, src.triangles);
  EXPECT_TRUE(r.exact()) << r.mismatched_triangles;
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(SharedMeshes, MorphPairs,
                         ::testing::Values(MorphCase{"spot.obj", "bunny.obj", "spot_bunny.pairs.json"},
                                           MorphCase{"blub_lowres.obj", "spot.obj", "blub_lowres_spot.pairs.json"},
                                           MorphCase{"bunny.obj", "blub_lowres.obj", "bunny_blub_lowres.pairs.json"}));

TEST(Morph, GraphMismatchIsAnErrorNamingTheChart) {
  auto a = rtm::load_obj(kData / "spot.obj");
  auto b = rtm::load_obj(kData / "bunny.obj");
  ASSERT_TRUE(a && b);
  // Pairs whose destination points are all on one side: the charts cannot match.
  std::vector<rtm::MorphPair> pairs = rtm::spread_pairs(compact(*a), compact(*b), 6, 0);
  std::swap(pairs[0].destination, pairs[3].destination);
  std::swap(pairs[1].destination, pairs[4].destination);
  // Grown charts only: the traced layout (the automatic fallback) makes one
  // graph for any pairs (MorphTraced below).
  rtm::MorphOptions grown;
  grown.layout = rtm::MorphLayout::grown;
  auto m = rtm::morph_bake(compact(*a), compact(*b), pairs, grown);
  if (!m) {
    EXPECT_NE(m.error().message.find("chart"), std::string::npos) << m.error().message;
  } else {
    // If the scrambled graphs happen to match, the result must still be exact.
    EXPECT_TRUE(rtm::compare_triangles(compact(*a).triangles, rtm::morph_triangles(*m, 0.0)).exact());
  }
}

// Issue 16: curves traced between the control points in the same order on
// both meshes give the same chart graph by construction (no hand-made pairs).
TEST(MorphTraced, SpreadPairsGiveOneGraphAndExactEnds) {
  auto a = rtm::load_obj(kData / "bunny.obj");
  auto b = rtm::load_obj(kData / "spot.obj");
  ASSERT_TRUE(a && b);
  const rtm::Mesh src = compact(*a), dst = compact(*b);
  rtm::MorphOptions options;
  options.layout = rtm::MorphLayout::traced;
  rtm::MorphBakeReport report;
  rtm::Result<rtm::MorphMesh> morph = rtm::make_error("not tried");
  std::vector<rtm::MorphPair> pairs;
  std::uint32_t attempt = 0;
  for (; attempt < 8 && !morph; ++attempt) {
    pairs = rtm::spread_pairs(src, dst, 6, attempt);
    morph = rtm::morph_bake(src, dst, pairs, options, &report);
  }
  ASSERT_TRUE(morph) << morph.error().message;
  RecordProperty("attempts", int(attempt));
  RecordProperty("refined_vertices", int(report.refined_vertices));
  const rtm::MorphMesh& m = *morph;
  EXPECT_EQ(report.layout, rtm::MorphLayout::traced);
  EXPECT_EQ(m.charts.size(), 2 * pairs.size() - 4) << "the faces of a triangulation of the control points";
  // The source's vertices keep their ids and positions; refinement only appends.
  ASSERT_GE(m.source_vertices, src.positions.size());
  for (std::size_t v = 0; v < src.positions.size(); ++v) {
    EXPECT_EQ(m.position0[v].x, src.positions[v].x);
    EXPECT_EQ(m.position0[v].z, src.positions[v].z);
  }
  EXPECT_TRUE(holds_at_every_t(m, 2));
  // The ends' regular triangulations: the refined source and destination;
  // what t = 0 and t = 1 draw: the inputs as given.
  EXPECT_GT(report.refined_vertices, 0u);
  EXPECT_EQ(regular_end_triangles(m, 0.0), 2 * m.source_vertices - 4);
  EXPECT_EQ(regular_end_triangles(m, 1.0), 2 * m.destination_vertex.size() - 4)
      << "t = 1 uses the (refined) destination's vertices only";
  EXPECT_TRUE(ends_are_inputs(m, src, dst));
}

/// Bakes without hand-made pairs and checks every t: closed manifold with the
/// Euler characteristic of a sphere, exact ends (morph_bake verifies them).
::testing::AssertionResult auto_morph_holds(const rtm::Mesh& src, const rtm::Mesh& dst, std::uint32_t max_attempts,
                                             std::string* summary) {
  const auto t0 = std::chrono::steady_clock::now();
  rtm::MorphBakeReport report;
  rtm::AutoPairsReport used;
  auto morph = rtm::morph_bake_auto(src, dst, 6, {}, &report, &used, max_attempts);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  char line[200];
  std::snprintf(line, sizeof line, "%s layout, %u attempt(s), %zu pairs, %zu Steiner points, %zu vertices added, %.1f s",
                morph ? (report.layout == rtm::MorphLayout::traced ? "traced" : "grown") : "no", used.attempts,
                used.pairs.size(), report.steiner_points, report.refined_vertices, seconds);
  *summary = line;
  if (!morph) return ::testing::AssertionFailure() << morph.error().message;
  if (auto r = holds_at_every_t(*morph, 2); !r) return r;
  if (report.refined_vertices == 0 &&
      !rtm::compare_triangles(src.triangles, rtm::morph_triangles(*morph, 0.0)).exact())
    return ::testing::AssertionFailure() << "t = 0 is not the source";
  return ::testing::AssertionSuccess();
}


// The CI-sized version of the campaign below: one pair, the destination
// turned and scaled.
TEST(MorphAuto, RotatedScaledDestinationBakesWithoutPairs) {
  const rtm::Mesh src = closed_input("blub_lowres.obj"), dst = rotated_scaled(closed_input("spot.obj"), 7);
  std::string summary;
  EXPECT_TRUE(auto_morph_holds(src, dst, 32, &summary)) << summary;
  RecordProperty("summary", summary);
}

// Issue 25: the destination end is the destination as given (turned and
// scaled here; the alignment only guides the correspondence), no inserted
// point is hidden at any t, and the vertex count goes smoothly from one end
// to the other: at every t 0.01 apart, at least 0.9x the coarser end's
// triangles and no drop of more than 10 %.
TEST(MorphAuto, EndsAsGivenNothingHiddenDetailTradedSmoothly) {
  const rtm::Mesh src = closed_input("bunny.obj"), dst = rotated_scaled(closed_input("blub_lowres.obj"), 5);
  auto m = rtm::morph_bake_auto(src, dst, 6);
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_FALSE(m->end_pose.identity());
  double size = 0;
  for (const auto& p : dst.positions) size = std::max(size, rtm::distance(p, dst.positions[0]));
  const std::vector<rtm::Vec3> p1 = rtm::morph_positions(*m, 1.0), p0 = rtm::morph_positions(*m, 0.0);
  for (std::uint32_t d = 0; d < dst.positions.size(); ++d)
    ASSERT_LT(rtm::distance(p1[m->destination_vertex[d]], dst.positions[d]), 1e-5 * size) << "destination vertex " << d;
  for (std::uint32_t s = 0; s < src.positions.size(); ++s) ASSERT_EQ(p0[s], src.positions[s]) << "source vertex " << s;
  std::vector<std::size_t> tris(101);
  for (int k = 0; k <= 100; ++k) {
    rtm::MorphFrameStats st;
    const auto t = rtm::morph_triangles(*m, k / 100.0, &st);
    tris[std::size_t(k)] = t.size();
    EXPECT_EQ(st.hidden, 0u) << "t = " << k / 100.0 << ": " << st.hidden << " of " << st.inserted << " hidden";
  }
  // The ends are the inputs, triangles included; between them the regular
  // triangulations of the refined inputs (the same surfaces), which the
  // smoothness goal is about: t = 0.01 ... 0.99 against the refined ends.
  EXPECT_TRUE(ends_are_inputs(*m, src, dst));
  // The path (MorphOptions::path_keys, default 3): zero at the ends (checked
  // above: t = 0 and 1 are the inputs), and at its keys the middle folds into
  // itself less than the straight blend of the same morph does (by a quarter
  // at least; the same counts without the path fail).
  ASSERT_EQ(m->path_keys, rtm::kMaxMorphPathKeys);
  ASSERT_EQ(m->path_offsets.size(), m->path_keys * m->position0.size());
  rtm::MorphMesh straight = *m;
  ASSERT_TRUE(rtm::bake_morph_path(straight, 0));
  EXPECT_TRUE(straight.path_offsets.empty());
  std::size_t folded = 0, folded_straight = 0;
  for (double t : {0.25, 0.5, 0.75}) {
    const auto tr = rtm::morph_triangles(*m, t);
    folded += rtm::self_intersecting_faces(rtm::morph_positions(*m, t), tr);
    folded_straight += rtm::self_intersecting_faces(rtm::morph_positions(straight, t), tr);
  }
  RecordProperty("self_intersecting_path", std::to_string(folded));
  RecordProperty("self_intersecting_straight", std::to_string(folded_straight));
  // Measured: 101 faces against 198 over the three t.
  EXPECT_LT(4 * folded, 3 * folded_straight) << "path " << folded << ", straight blend " << folded_straight;
  EXPECT_FALSE(rtm::bake_morph_path(straight, rtm::kMaxMorphPathKeys + 1));
  tris[0] = regular_end_triangles(*m, 0.0), tris[100] = regular_end_triangles(*m, 1.0);
  const double coarser = double(std::min(tris[0], tris[100]));
  for (int k = 1; k <= 100; ++k) {
    EXPECT_GE(double(tris[std::size_t(k)]), 0.9 * coarser) << "t = " << k / 100.0;
    EXPECT_GE(double(tris[std::size_t(k)]), 0.9 * double(tris[std::size_t(k - 1)])) << "t = " << k / 100.0;
  }
  // The end pose survives the asset, and a tampered one is refused at load,
  // naming it.
  const auto dir = std::filesystem::temp_directory_path() / ("rtmesh_endpose_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / "m.gltf";
  ASSERT_TRUE(rtm::write_morph_asset(*m, path));
  {
    auto asset = rtm::load_asset(path);
    ASSERT_TRUE(asset) << asset.error().message;
    const rtm::MorphMesh& l = *asset->primitives[0].morph;
    EXPECT_FALSE(l.end_pose.identity());
    ASSERT_EQ(l.path_keys, m->path_keys);
    ASSERT_EQ(l.path_offsets.size(), m->path_offsets.size());
    for (std::size_t i = 0; i < l.path_offsets.size(); ++i)
      ASSERT_LT(rtm::distance(l.path_offsets[i], m->path_offsets[i]), 1e-5 * size) << "path offset " << i;
    const std::vector<rtm::Vec3> q1 = rtm::morph_positions(l, 1.0);
    for (std::uint32_t d = 0; d < dst.positions.size(); ++d)
      ASSERT_LT(rtm::distance(q1[l.destination_vertex[d]], dst.positions[d]), 1e-4 * size) << "loaded, vertex " << d;
    EXPECT_FALSE(l.source_input_triangles.empty() && l.destination_input_triangles.empty()) << "nothing refined?";
    EXPECT_TRUE(ends_are_inputs(l, src, dst)) << "loaded";
    // The fallback (a rebuild that cannot be trusted) draws the source
    // input's own triangles, as t = 0 does.
    rtm::PrimitiveRebuilder r(asset->primitives[0], {});
    r.force_fallback("test");
    std::vector<std::uint32_t> idx(r.index_count());
    idx.resize(r.write_indices(idx));
    std::vector<rtm::Tri> drawn;
    for (std::size_t i = 0; i + 2 < idx.size(); i += 3) drawn.push_back({idx[i], idx[i + 1], idx[i + 2]});
    EXPECT_TRUE(rtm::compare_triangles(l.source_input_triangles, drawn).exact()) << "fallback";
  }
  std::string text;
  {
    std::ifstream in(path);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  // The value after `key` (searched from `from`) replaced in the written
  // file: the load's error message ("" if it loads).
  auto tampered = [&](const char* from, const char* key, const char* value) -> std::string {
    std::string t = text;
    const std::size_t at = t.find(from);
    if (at == std::string::npos) return "no " + std::string(from);
    const std::size_t k = t.find(key, at);
    if (k == std::string::npos) return "no " + std::string(key);
    const std::size_t colon = t.find(':', k), end = t.find_first_of(",}", colon);
    t.replace(colon + 1, end - colon - 1, value);
    {
      std::ofstream out(path);
      out << t;
    }
    auto loaded = rtm::load_asset(path);
    return loaded ? std::string() : loaded.error().message;
  };
  const std::string bad_pose = tampered("\"end_pose\"", "\"scale\"", "-2");
  EXPECT_NE(bad_pose.find("end_pose: not a similarity"), std::string::npos) << bad_pose;
  // A path whose offsets do not match its keys is refused, naming it.
  const std::string bad_path = tampered("\"path_keys\"", "\"path_keys\"", "2");
  EXPECT_NE(bad_path.find("path_offsets"), std::string::npos) << bad_path;
  std::filesystem::remove_all(dir);

  // The aligned end on request: t = 1 in the source's frame, no end pose.
  rtm::MorphOptions keep;
  keep.aligned_end = true;
  auto a = rtm::morph_bake_auto(src, dst, 6, keep);
  ASSERT_TRUE(a) << a.error().message;
  EXPECT_TRUE(a->end_pose.identity());
}

// Feature pairs (issue 16.2): the tips do not depend on pose or scale (a
// turned, scaled copy gets the same vertices, matched onto themselves), and
// two different animals get some tips matched (bunny ears, armadillo limbs).
TEST(MorphAuto, FeaturePairsAreTipsMatchedInTheAlignedPose) {
  const rtm::Mesh bunny = closed_input("bunny.obj"), armadillo = closed_input("armadillo.obj");
  for (unsigned seed : {1u, 2u, 3u}) {
    const rtm::Mesh turned = rotated_scaled(bunny, seed);
    const rtm::Similarity pose = rtm::align_pose(bunny, turned);
    std::size_t matched = 0;
    const auto pairs = rtm::feature_pairs(bunny, turned, 6, pose, &matched);
    EXPECT_GE(matched, 3u) << "seed " << seed;
    EXPECT_GE(pairs.size(), 6u);
    double size = 0;
    for (const auto& p : bunny.positions) size = std::max(size, rtm::distance(p, bunny.positions[0]));
    for (std::size_t k = 0; k < matched; ++k)
      EXPECT_LT(rtm::distance(pairs[k].source, pose.apply(pairs[k].destination)), 0.01 * size)
          << "seed " << seed << ": tip " << k << " is matched onto itself";
  }
  std::size_t matched = 0;
  const auto pairs = rtm::feature_pairs(bunny, armadillo, 6, rtm::align_pose(bunny, armadillo), &matched);
  EXPECT_GE(matched, 2u);
  EXPECT_EQ(pairs.size(), std::max<std::size_t>(6, matched));
}


// Correspondence under pose and scale: a mesh morphed onto a turned, scaled
// copy of itself should map every vertex onto itself (mean |p1 - p0| over the
// source vertices, in units of the mesh's size). The tips are intrinsic, so
// the feature attempt gives the identity; spread extremes of the turned copy
// need not be the same vertices (spot, Fox: 4-19 % of the size off).
TEST(MorphAuto, SelfMorphOntoATurnedCopyIsTheIdentity) {
  for (const char* name : {"spot.obj", "Fox.glb"}) {
    const rtm::Mesh m = closed_input(name), turned = rotated_scaled(m, 2);
    auto error = [&](const rtm::MorphMesh& mm) { return self_morph_error(m, mm); };
    rtm::AutoPairsReport used;
    auto a = rtm::morph_bake_auto(m, turned, 6, {}, nullptr, &used);
    ASSERT_TRUE(a) << name << ": " << a.error().message;
    EXPECT_GE(used.feature_points, 2u) << name;
    EXPECT_LT(error(*a), 1e-6) << name << ": the feature attempt maps the mesh onto itself";
    auto b = rtm::morph_bake(m, turned, rtm::spread_pairs(m, turned, 6, 0, used.pose));
    ASSERT_TRUE(b) << name << ": " << b.error().message;
    RecordProperty(std::string("spread_error_") + name, std::to_string(error(*b)));
  }
}

// The correspondence against a ground truth (issue 25; tests/benchmarks/
// morph_truth is the benchmark): the bunny onto its own isotropic remesh
// (CGAL, 1.3x the mean edge: other connectivity, the same surface), turned 30
// degrees and shifted. At t = 1 each source vertex should stand on its own
// turned position, with guide_curves and pose_pairs (the guided
// correspondence). Measured on 8bb1791: mean 1.9 %, p95 3.6 % of the
// diagonal; with both off (the plain correspondence: each mesh's own
// shortest curves and tip-matched pairs) 4.0 % and 8.3 %: this test fails
// then. The default bake (choose_correspondence) keeps the plain one here:
// its middle crumples less (2.1 % of the faces against 3.2 %).
TEST(MorphAuto, RemeshedTurnedCopyMapsNearItsTruth) {
  const rtm::Mesh m = closed_input("bunny.obj");
  double edge = 0;
  for (const rtm::Tri& t : m.triangles)
    for (int k = 0; k < 3; ++k) edge += rtm::distance(m.positions[t[k]], m.positions[t[(k + 1) % 3]]);
  edge /= double(3 * m.triangles.size());
  rtm::Mesh remeshed;
  rtm::cgal::isotropic_remesh(m.positions, m.triangles, 1.3 * edge, 3, remeshed.positions, remeshed.triangles);
  ASSERT_GT(remeshed.triangles.size(), 100u);
  // The truth: a turn of 30 degrees about (0.6, 0, 0.8) and a shift.
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6), ax = 0.6, az = 0.8;
  auto truth = [&](rtm::Vec3 p) {
    const double dot = ax * p.x + az * p.z;
    const rtm::Vec3 cr{-az * p.y, az * p.x - ax * p.z, ax * p.y};  // axis x p
    return rtm::Vec3{p.x * c + cr.x * s + ax * dot * (1 - c) + 0.3, p.y * c + cr.y * s + 0.1,
                     p.z * c + cr.z * s + az * dot * (1 - c) - 0.2};
  };
  for (rtm::Vec3& p : remeshed.positions) p = truth(p);
  rtm::MorphOptions options;
  options.guide_curves = options.pose_pairs = true;  // the guided correspondence: what this test is about
  auto mm = rtm::morph_bake_auto(m, remeshed, 6, options);
  ASSERT_TRUE(mm) << mm.error().message;
  const std::vector<rtm::Vec3> p1 = rtm::morph_positions(*mm, 1.0);
  rtm::Vec3 lo = remeshed.positions[0], hi = lo;
  for (const rtm::Vec3& p : remeshed.positions)
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)}, hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  const double diag = rtm::distance(lo, hi);
  std::vector<double> err;
  for (std::size_t v = 0; v < m.positions.size(); ++v) err.push_back(rtm::distance(p1[v], truth(m.positions[v])) / diag);
  double mean = 0;
  for (double e : err) mean += e / double(err.size());
  std::sort(err.begin(), err.end());
  const double p95 = err[std::size_t(0.95 * double(err.size()))];
  RecordProperty("mean", std::to_string(mean));
  RecordProperty("p95", std::to_string(p95));
  EXPECT_LT(mean, 0.03);
  EXPECT_LT(p95, 0.06);
}

// The default bake tries the plain and the guided correspondence and keeps
// the one whose middle crumples less on the straight blend (morph_crumpling,
// the bake's own self-intersection count), then bakes its path. blub -> Fox:
// measured 6.0 % of the faces (plain) against 4.0 % (guided) at the worst of
// t = 0.25 / 0.5 / 0.75.
TEST(MorphAuto, DefaultKeepsTheCorrespondenceThatCrumplesLess) {
  const rtm::Mesh a = closed_input("blub_lowres.obj"), b = closed_input("Fox.glb");
  auto without_path = [](rtm::MorphMesh m) {
    EXPECT_TRUE(rtm::bake_morph_path(m, 0));
    return m;
  };
  rtm::AutoPairsReport used;
  auto chosen = rtm::morph_bake_auto(a, b, 6, {}, nullptr, &used);
  ASSERT_TRUE(chosen) << chosen.error().message;
  EXPECT_EQ(chosen->path_keys, rtm::kMaxMorphPathKeys);
  ASSERT_GE(used.crumpling_plain, 0);
  ASSERT_GE(used.crumpling_guided, 0);
  EXPECT_EQ(used.guided, used.crumpling_guided < used.crumpling_plain);
  const rtm::MorphMesh straight = without_path(*chosen);
  EXPECT_EQ(rtm::morph_crumpling(straight), std::min(used.crumpling_plain, used.crumpling_guided));
  // The score is CGAL's count: the chosen morph's worst t, measured by the oracle.
  double worst = 0;
  for (double t : {0.25, 0.5, 0.75}) {
    const auto tris = rtm::morph_triangles(straight, t);
    worst = std::max(worst, double(rtm::cgal::self_intersecting_faces(rtm::morph_positions(straight, t), tris)) /
                                double(tris.size()));
  }
  EXPECT_DOUBLE_EQ(worst, rtm::morph_crumpling(straight));
  // Off: the plain one, the same as the first of the two bakes.
  rtm::MorphOptions plain;
  plain.choose_correspondence = false;
  rtm::AutoPairsReport used_plain;
  auto p = rtm::morph_bake_auto(a, b, 6, plain, nullptr, &used_plain);
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_FALSE(used_plain.guided);
  EXPECT_EQ(rtm::morph_crumpling(without_path(*p)), used.crumpling_plain);
  RecordProperty("crumpling_plain", std::to_string(used.crumpling_plain));
  RecordProperty("crumpling_guided", std::to_string(used.crumpling_guided));
  RecordProperty("crumpling_chosen_with_path", std::to_string(rtm::morph_crumpling(*chosen)));
  EXPECT_TRUE(used.guided) << "measured: the guided one crumples less on this pair";
}

// A destination eight times larger (the armadillo: its limbs crowd a chart
// until Steiner points split it) and one seven times coarser (the Fox, 290
// vertices: faces of the layout without room for a diagonal).
TEST(MorphAuto, LargeAndCoarseDestinationsBakeWithoutPairs) {
  for (const auto& [a, b] : {std::pair{"bunny.obj", "armadillo.obj"}, std::pair{"blub_lowres.obj", "Fox.glb"}}) {
    std::string summary;
    EXPECT_TRUE(auto_morph_holds(closed_input(a), closed_input(b), 16, &summary)) << a << " -> " << b << ": " << summary;
    RecordProperty(std::string(a) + "_" + b, summary);
  }
}

// Issue 16's campaign (outside CI: RTMESH_MORPH_CAMPAIGN=1): every ordered
// pair of the closed genus-0 shared meshes, each as given and with the
// destination under 3 random rotations and scales in [0.5, 2]. Prints one
// line per case; RTMESH_MORPH_CAMPAIGN_ATTEMPTS (default 64) bounds the tries.
TEST(MorphAuto, CampaignOverTheClosedSharedMeshes) {
  if (!std::getenv("RTMESH_MORPH_CAMPAIGN")) GTEST_SKIP() << "set RTMESH_MORPH_CAMPAIGN=1 (long)";
  const char* env = std::getenv("RTMESH_MORPH_CAMPAIGN_ATTEMPTS");
  const std::uint32_t attempts = env ? std::uint32_t(std::atoi(env)) : 64;
  std::vector<std::string> names = {"bunny.obj", "blub_lowres.obj", "spot.obj", "armadillo.obj", "hammer.obj", "Fox.glb"};
  if (const char* only = std::getenv("RTMESH_MORPH_CAMPAIGN_MESHES")) {
    names.clear();
    for (std::string s = only; !s.empty();) {
      const auto c = s.find(',');
      names.push_back(s.substr(0, c));
      s = c == std::string::npos ? "" : s.substr(c + 1);
    }
  }
  std::map<std::string, rtm::Mesh> meshes;
  for (const auto& n : names) meshes[n] = closed_input(n);
  int ok = 0, total = 0;
  for (const auto& a : names)
    for (const auto& b : names) {
      if (a == b) continue;
      for (unsigned k = 0; k < 4; ++k) {
        const rtm::Mesh dst = k == 0 ? meshes[b] : rotated_scaled(meshes[b], 1000 * k + unsigned(total));
        std::string summary;
        const auto r = auto_morph_holds(meshes[a], dst, attempts, &summary);
        ++total, ok += bool(r);
        std::printf("%s -> %s %s: %s: %s\n", a.c_str(), b.c_str(), k == 0 ? "as given" : ("turned #" + std::to_string(k)).c_str(),
                    r ? "ok" : "FAIL", summary.c_str());
        if (!r) std::printf("    %s\n", r.message());
        std::fflush(stdout);
        EXPECT_TRUE(r) << a << " -> " << b << " case " << k << ": " << summary;
      }
    }
  std::printf("%d of %d cases bake without pairs and hold at every t\n", ok, total);
}

TEST(Morph, DifferentGenusIsRefused) {
  auto a = rtm::load_obj(kData / "spot.obj");
  auto b = rtm::load_obj(kData / "hand_lowres.obj");  // open: one boundary loop
  ASSERT_TRUE(a && b);
  auto m = rtm::morph_bake(compact(*a), compact(*b), rtm::spread_pairs(compact(*a), compact(*b), 6));
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find("topology"), std::string::npos) << m.error().message;
}

/// A random triangulation of the unit disk: `rim` points on the circle,
/// `inner` random points inside, Delaunay (regular with zero weights).
rtm::Triangulation2 disk(std::size_t rim, std::size_t inner, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.9, 0.9), jitter(-0.3, 0.3);
  rtm::Triangulation2 t;
  for (std::size_t i = 0; i < rim; ++i) {
    const double a = 2 * M_PI * (double(i) + jitter(rng)) / double(rim);
    t.points.push_back({float(std::cos(a)), float(std::sin(a))});
  }
  while (t.points.size() < rim + inner) {
    const rtm::Vec2 p{float(u(rng)), float(u(rng))};
    if (std::hypot(p.x, p.y) < 0.92) t.points.push_back(p);
  }
  std::vector<double> zero(t.points.size(), 0.0);
  t.triangles = rtm::regular_triangulation(t.points, zero).triangles;
  return t;
}

TEST(Morph2D, TwoDiskTriangulationsMorphThroughValidTriangulations) {
  const rtm::Triangulation2 a = disk(24, 60, 1), b = disk(17, 110, 2);
  ASSERT_TRUE(rtm::validate_triangulation(a));
  ASSERT_TRUE(rtm::validate_triangulation(b));
  auto m = rtm::morph_bake_2d(a, b);
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_TRUE(rtm::compare_triangles(a.triangles, rtm::morph_triangles(*m, 0.0)).exact());
  std::vector<rtm::Tri> dref;
  for (rtm::Tri t : b.triangles) {
    for (auto& v : t) v = m->destination_vertex[v];
    dref.push_back(t);
  }
  EXPECT_TRUE(rtm::compare_triangles(dref, rtm::morph_triangles(*m, 1.0)).exact());
  for (int k = 0; k <= 20; ++k) {
    const double t = k / 20.0;
    std::vector<rtm::Vec2> uv;
    std::vector<double> w;
    std::vector<std::uint32_t> ids;
    rtm::morph_chart_points(*m, 0, t, uv, w, ids);
    const rtm::RegularTriangulation rt = rtm::regular_triangulation(uv, w);  // local ids
    // Only the vertices of the triangulation, renumbered, must form a
    // triangulation of their convex hull.
    std::vector<std::uint32_t> id(uv.size(), UINT32_MAX);
    rtm::Triangulation2 tt;
    for (rtm::Tri f : rt.triangles) {
      for (auto& v : f) {
        if (id[v] == UINT32_MAX) id[v] = std::uint32_t(tt.points.size()), tt.points.push_back(uv[v]);
        v = id[v];
      }
      tt.triangles.push_back(f);
    }
    const rtm::Status s = rtm::validate_triangulation(tt);
    EXPECT_TRUE(s) << "t = " << t << ": " << (s ? "" : s.error().message);
  }
}

}  // namespace
