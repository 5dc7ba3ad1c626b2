// morph_quality: what a morph looks like between its ends (issue 25).
//
//   morph_quality SRC DST [--pairs P.json] [--no-align] [--guide] [--pose-pairs] [--plain] [--cotan] [--schedule geometric|paper]
//                 [--subdiv-source N] [--subdiv-destination N] [--pose-only] [--linear-path] [--json]
//
// --subdiv-*: the input refined by N levels of Loop subdivision first (a
// large pair made here: armadillo x1 onto bunny x2 is about 100k union
// vertices).
//
// Bakes SRC -> DST the way `rtmesh morph-bake` does (pairs from the file, or
// none: morph_bake_auto), then evaluates the morph at every t = 0, 0.01, ...,
// 1 and reports, per t of the table (0, 0.01, 0.25, 0.5, 0.75, 0.99, 1):
// triangles, inserted and hidden points, edges that are not shared by
// exactly two faces, and the faces that take part in a self-intersection
// (CGAL PMP, rtmesh::cgal), and beside it the same on the straight blend
// (the morph without its path; --linear-path bakes none). Over every t in
// [0.01, 0.99]: the largest self-intersecting fraction on both, the largest
// hidden / inserted, the smallest triangles / the coarser end's, and the
// largest drop in triangles between two t 0.01 apart (the ends counted by
// their regular triangulations, the refined inputs). The ends against the
// inputs as given: symmetric Hausdorff distance / bounding-box diagonal of
// the input. Progress on stderr.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rt_mesh/asset/obj.h"
#include "rt_mesh/asset/gltf.h"
#include "rt_mesh/asset/json.h"
#include "rt_mesh/core/self_intersection.h"
#include "rt_mesh/asset/scene.h"
#include "rt_mesh/bake/morph/morph_bake.h"
#include "rt_mesh/bake/subdiv.h"
#include "bench_mesh.h"
#include "rt_mesh/cgal/mesh_metrics.h"
#include "rt_mesh/core/mesh.h"
#include "rt_mesh/runtime/executor.h"
#include "rt_mesh/runtime/morph_eval.h"

namespace {

rtm::Mesh input(const std::string& path) {
  auto mesh = rtm::load_single_mesh(path);
  if (!mesh) throw std::runtime_error(mesh.error().message);
  return std::move(mesh.value());
}


std::size_t open_edges(const std::vector<rtm::Tri>& tris) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
  for (const rtm::Tri& f : tris)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = f[std::size_t(k)], b = f[std::size_t((k + 1) % 3)];
      ++edges[{std::min(a, b), std::max(a, b)}];
    }
  std::size_t bad = 0;
  for (const auto& [e, n] : edges) bad += n != 2;
  return bad;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  std::string src, dst, pairs_path;
  bool json = false, pose_only = false;
  int subdiv_a = 0, subdiv_b = 0;
  rtm::MorphOptions options;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--json") json = true;
    else if (args[i] == "--pose-only") pose_only = true;
    else if (args[i] == "--no-align") options.align = false;
    else if (args[i] == "--cotan") options.parameterization = rtm::EdgeWeighting::cotan_clamped;
    else if (args[i] == "--guide") options.guide_curves = true;
    else if (args[i] == "--pose-pairs") options.pose_pairs = true;
    else if (args[i] == "--plain") options.choose_correspondence = false;
    else if (args[i] == "--linear-path") options.path_keys = 0;
    else if (args[i] == "--pairs" && i + 1 < args.size()) pairs_path = args[++i];
    else if (args[i] == "--subdiv-source" && i + 1 < args.size()) subdiv_a = std::stoi(args[++i]);
    else if (args[i] == "--subdiv-destination" && i + 1 < args.size()) subdiv_b = std::stoi(args[++i]);
    else if (args[i] == "--schedule" && i + 1 < args.size()) {
      const std::string s = args[++i];
      options.schedule = s == "paper" ? rtm::MorphSchedule::paper : rtm::MorphSchedule::geometric;
    } else if (src.empty()) src = args[i];
    else if (dst.empty()) dst = args[i];
    else {
      std::fprintf(stderr, "morph_quality: unexpected argument %s\n", args[i].c_str());
      return 2;
    }
  }
  if (dst.empty()) {
    std::fprintf(stderr, "usage: morph_quality SRC DST [--pairs P.json] [--no-align] [--guide] [--pose-pairs] [--plain] [--cotan] [--schedule geometric|paper] [--json]\n");
    return 2;
  }
  try {
    auto refined = [](rtm::Mesh m, int levels) {
      if (levels <= 0) return m;
      auto r = rtm::loop_subdivide(m, levels);
      if (!r) throw std::runtime_error(r.error().message);
      return std::move(r->mesh);
    };
    const rtm::Mesh a = refined(input(src), subdiv_a), b = refined(input(dst), subdiv_b);
    rtm::ThreadPool pool(2);  // the bake's two correspondences at once (as rtmesh morph-bake), then the evaluation
    options.executor = &pool;
    const auto t0 = std::chrono::steady_clock::now();
    rtm::Result<rtm::MorphMesh> baked = rtm::make_error("not baked");
    rtm::MorphBakeReport report;
    rtm::AutoPairsReport used;
    if (pose_only) {  // how well the pose fits, nothing baked
      const rtm::Similarity pose = rtm::align_pose(a, b);
      std::printf("%s\n", nlohmann::json{{"source", src}, {"destination", dst},
                                         {"pose_misfit", rtm::pose_misfit(a, b, pose)}}.dump().c_str());
      return 0;
    }
    if (!pairs_path.empty()) {
      auto p = rtm::load_pairs(pairs_path);
      if (!p) throw std::runtime_error(p.error().message);
      baked = rtm::morph_bake(a, b, *p, options, &report);
    } else {
      baked = rtm::morph_bake_auto(a, b, 6, options, &report, &used);
    }
    if (!baked) throw std::runtime_error(src + " -> " + dst + ": " + baked.error().message);
    const double bake_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const rtm::MorphMesh& m = *baked;
    rtm::MorphEvaluator evaluator(m, &pool);
    // The same morph on the straight blend (no path): its crumpling beside.
    rtm::MorphMesh straight = m;
    straight.path_keys = 0, straight.path_offsets.clear();
    double max_self = 0, max_self_linear = 0, max_self_t = 0, max_self_linear_t = 0;
    std::vector<double> self_by_t(101, 0), self_linear_by_t(101, 0);
    const rtm::MorphEnds& ends = evaluator.ends();

    struct Row {
      double t;
      std::size_t triangles, inserted, hidden, open, self, self_core, self_linear;
    };
    std::vector<Row> rows;
    const double table[] = {0, 0.01, 0.25, 0.5, 0.75, 0.99, 1};
    std::vector<std::size_t> tris_at(101);
    double max_hidden = 0, min_ratio = 1e9, max_drop = 0, worst_hidden_t = 0, worst_ratio_t = 0, worst_drop_t = 0;
    std::vector<rtm::Tri> end0, end1;
    double eval_s = 0;  // MorphEvaluator over the 101 t in order, 2 threads
    for (int k = 0; k <= 100; ++k) {
      const double t = k / 100.0;
      rtm::MorphFrameStats st;
      std::vector<rtm::Tri> tris;
      const auto e0 = std::chrono::steady_clock::now();
      auto per = evaluator.chart_triangles(t, &st, &pool);
      eval_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - e0).count();
      for (auto& c : per) tris.insert(tris.end(), c.begin(), c.end());
      tris_at[std::size_t(k)] = tris.size();
      if (k == 0) end0 = tris;
      if (k == 100) end1 = tris;
      if (k >= 1 && k <= 99 && !tris.empty()) {  // core counts at every t, on the path and on the straight blend
        const double f = double(rtm::self_intersecting_faces(rtm::morph_positions(m, t), tris)) / double(tris.size());
        const double fl = m.path_keys == 0 ? f
                                           : double(rtm::self_intersecting_faces(rtm::morph_positions(straight, t), tris)) /
                                                 double(tris.size());
        self_by_t[std::size_t(k)] = f, self_linear_by_t[std::size_t(k)] = fl;
        if (f > max_self) max_self = f, max_self_t = t;
        if (fl > max_self_linear) max_self_linear = fl, max_self_linear_t = t;
      }
      if (k >= 1 && k <= 99) {
        const double h = double(st.hidden) / double(std::max<std::size_t>(st.inserted, 1));
        if (h > max_hidden) max_hidden = h, worst_hidden_t = t;
      }
      const bool in_table = std::find_if(std::begin(table), std::end(table), [&](double x) {
                              return std::abs(x - t) < 1e-9;
                            }) != std::end(table);
      if (in_table) {
        const std::vector<rtm::Vec3> pos = rtm::morph_positions(m, t);
        const std::size_t self = rtm::cgal::self_intersecting_faces(pos, tris);
        // The bake's own count (core/self_intersection.h), beside CGAL's: the same on morphs so far.
        const std::size_t self_core = rtm::self_intersecting_faces(pos, tris);
        const std::size_t self_linear = rtm::self_intersecting_faces(rtm::morph_positions(straight, t), tris);
        rows.push_back({t, tris.size(), st.inserted, st.hidden, open_edges(tris), self, self_core, self_linear});
        std::fprintf(stderr, "\r%s -> %s: t = %.2f", src.c_str(), dst.c_str(), t);
      }
    }
    // Ratios and drops against the ends' regular triangulations (the refined
    // inputs, the same surfaces with the traced layout's extra vertices): the
    // switch to the inputs' own triangles at t = 0 and 1 moves no point.
    const std::size_t reg0 = rtm::morph_triangles(m, 0, nullptr, &ends, rtm::MorphEndTriangles::regular).size();
    const std::size_t reg1 = rtm::morph_triangles(m, 1, nullptr, &ends, rtm::MorphEndTriangles::regular).size();
    tris_at[0] = reg0, tris_at[100] = reg1;
    const double coarser = double(std::min(tris_at[0], tris_at[100]));
    // The same 101 t one-shot (every chart triangulated afresh at each t).
    double oneshot_s = 0;
    for (int k = 0; k <= 100; ++k) {
      const auto e0 = std::chrono::steady_clock::now();
      const auto per = rtm::morph_chart_triangles(m, k / 100.0, nullptr, &pool, &ends);
      oneshot_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - e0).count();
    }
    for (int k = 1; k <= 99; ++k) {
      const double r = double(tris_at[std::size_t(k)]) / coarser;
      if (r < min_ratio) min_ratio = r, worst_ratio_t = k / 100.0;
    }
    for (int k = 1; k <= 100; ++k) {
      const double prev = double(tris_at[std::size_t(k - 1)]), now = double(tris_at[std::size_t(k)]);
      const double drop = prev > 0 ? (prev - now) / prev : 0;
      if (drop > max_drop) max_drop = drop, worst_drop_t = k / 100.0;
    }
    // The ends against the inputs as given.
    const double da = bench::bounding_diagonal(a.positions), db = bench::bounding_diagonal(b.positions);
    const auto h0 = rtm::cgal::surface_distance(rtm::morph_positions(m, 0), end0, a.positions, a.triangles, 1e-4 * da, 2000);
    const auto h1 = rtm::cgal::surface_distance(rtm::morph_positions(m, 1), end1, b.positions, b.triangles, 1e-4 * db, 2000);
    const std::size_t self_a = rtm::cgal::self_intersecting_faces(a.positions, a.triangles);
    const std::size_t self_b = rtm::cgal::self_intersecting_faces(b.positions, b.triangles);
    std::fprintf(stderr, "\r%*s\r", 60, "");
    if (json) {
      nlohmann::json j;
      j["source"] = src, j["destination"] = dst, j["bake_seconds"] = bake_s;
      j["source_faces"] = a.triangles.size(), j["destination_faces"] = b.triangles.size();
      j["union_vertices"] = m.position0.size();
      if (pairs_path.empty()) {
        j["pose_misfit"] = rtm::pose_misfit(a, b, used.pose), j["attempts"] = used.attempts, j["guided"] = used.guided;
        j["crumpling"] = {used.crumpling_plain, used.crumpling_guided};  // plain, guided (-1: not baked)
      }
      j["input_self_intersecting_faces"] = {self_a, self_b};
      j["max_hidden_over_inserted"] = max_hidden, j["max_hidden_t"] = worst_hidden_t;
      j["min_triangles_over_coarser_end"] = min_ratio, j["min_triangles_t"] = worst_ratio_t;
      j["max_drop"] = max_drop, j["max_drop_t"] = worst_drop_t;
      j["path_keys"] = m.path_keys;
      j["self_intersecting_fraction_by_t"] = self_by_t, j["self_intersecting_fraction_linear_by_t"] = self_linear_by_t;
      j["max_self_intersecting_fraction"] = max_self, j["max_self_intersecting_t"] = max_self_t;
      j["max_self_intersecting_fraction_linear"] = max_self_linear, j["max_self_intersecting_linear_t"] = max_self_linear_t;
      j["end_hausdorff"] = {h0.hausdorff / da, h1.hausdorff / db};
      j["end_faces"] = {end0.size(), end1.size()};
      j["regular_end_faces"] = {reg0, reg1};
      j["eval_ms_mean"] = eval_s / 101 * 1e3;
      j["eval_oneshot_ms_mean"] = oneshot_s / 101 * 1e3;
      j["eval_charts_kept"] = evaluator.counts().kept, j["eval_charts_rebuilt"] = evaluator.counts().rebuilt;
      for (const Row& r : rows)
        j["rows"].push_back({{"t", r.t}, {"triangles", r.triangles}, {"inserted", r.inserted}, {"hidden", r.hidden},
                             {"open_edges", r.open}, {"self_intersecting_faces", r.self}, {"self_intersecting_faces_core", r.self_core},
                             {"self_intersecting_fraction", double(r.self) / double(std::max<std::size_t>(r.triangles, 1))},
                             {"self_intersecting_faces_linear", r.self_linear}});
      std::printf("%s\n", j.dump().c_str());
    } else {
      std::printf("%s -> %s: bake %.2f s, %zu union vertices; inputs %zu / %zu faces (%zu / %zu self-intersecting)\n",
                  src.c_str(), dst.c_str(), bake_s, m.position0.size(), a.triangles.size(), b.triangles.size(), self_a,
                  self_b);
      std::printf("%6s %9s %9s %7s %6s %12s %20s\n", "t", "triangles", "inserted", "hidden", "open", "self-isect",
                  "(straight blend)");
      for (const Row& r : rows)
        std::printf("%6.2f %9zu %9zu %7zu %6zu %6zu (%.2f%%) %6zu (%.2f%%)\n", r.t, r.triangles, r.inserted, r.hidden, r.open,
                    r.self, 100.0 * double(r.self) / double(std::max<std::size_t>(r.triangles, 1)), r.self_linear,
                    100.0 * double(r.self_linear) / double(std::max<std::size_t>(r.triangles, 1)));
      std::printf("self-intersecting over t in [0.01, 0.99] (%u path keys): max %.2f%% (t %.2f); straight blend max %.2f%% (t %.2f)\n",
                  m.path_keys, 100 * max_self, max_self_t, 100 * max_self_linear, max_self_linear_t);
      std::printf("over t in [0.01, 0.99]: hidden/inserted max %.4f (t %.2f); triangles/coarser end min %.3f (t %.2f); "
                  "largest drop per 0.01 %.3f (t %.2f)\n",
                  max_hidden, worst_hidden_t, min_ratio, worst_ratio_t, max_drop, worst_drop_t);
      std::printf("evaluation: %.2f ms per t (mean of 101 in order, 2 threads, MorphEvaluator: %zu chart steps moved and "
                  "flipped, %zu rebuilt); one-shot %.2f ms per t\n",
                  eval_s / 101 * 1e3, evaluator.counts().kept, evaluator.counts().rebuilt, oneshot_s / 101 * 1e3);
      std::printf("ends vs inputs: Hausdorff / diagonal %.2e at t = 0 (%zu faces, input %zu), %.2e at t = 1 (%zu faces, input %zu)\n",
                  h0.hausdorff / da, end0.size(), a.triangles.size(), h1.hausdorff / db, end1.size(), b.triangles.size());
      std::printf("refined ends (regular triangulations, what 0 < t < 1 grows from): %zu / %zu faces\n", reg0, reg1);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "morph_quality: %s\n", e.what());
    return 1;
  }
  return 0;
}
