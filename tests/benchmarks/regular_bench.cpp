// regular_bench — weights and reconstruction on uniform Tutte disks.
//
// Inputs: Delaunay disks of about 1k, 10k and 100k vertices (a ring of
// boundary points on the unit circle plus interior points, triangulated by
// rtm::regular_triangulation with zero weights): "disk*" with uniform random
// interior points, "hex*" with a jittered triangular lattice. They are lifted
// to a bumpy surface z = f(x, y) and flattened again by the uniform Tutte
// embedding (rtm::tutte_disk). The Triangulation2 is {uv, mesh
// triangles}; the stresses are uniform 1, so rtm::lift_weights applies. The
// shared mountain.obj (a real disk mesh, 25.6k vertices) is a fourth input.
//
// Benchmarks, per input: the paper LP, the margin LP, the Maxwell–Cremona
// lifting, the regular triangulation of the lifted weights (rtmesh's own
// kernel, then CGAL's as the baseline), and
// analyze_triangulation for reference. Counters: vertices, rows (interior
// edges), verts/s (vertices per wall-clock second), exact (1 when the weights
// reproduce T exactly with no hidden vertex; checked once per benchmark, after
// the timed loop, on the weights the loop computed), min_margin (smallest
// normalized edge row of those weights).
//
// The margin LP (one extra column in every row, massively degenerate) is far
// slower than the paper LP. Started from the stretched lifting weights (CLP's
// primal values pass, see lp_clp.cpp) it takes about 0.2 s at 1k and 20-40 s
// at 10k vertices on the 2-core dev machine (from scratch: 1.3 s and more
// than 12 minutes). At 100k, with --rtm_margin_max_seconds=300 (CLP counts
// CPU seconds): disk100k stopped after 330 s CPU / 701 s wall (loaded
// machine) at margin 5.2631 (CLP's value 5.26866, not proven optimal), hex100k
// after 313 s CPU / 400 s wall at 5.75979; both exact. By default it runs only
// on inputs of up to 20000 vertices; the larger ones appear in the table as
// skipped. --rtm_margin_max_vertices=N
// (our own flag, taken out before Google Benchmark parses the rest) raises
// the cap; --rtm_margin_max_seconds=S passes WeightOptions::margin_max_seconds
// (CLP checks it only now and then; the result is then the best point
// reached, counter optimal=0). The LPs on mountain (uniform Tutte of a real mesh: crowded) ran
// over 9 minutes for one paper solve; they are skipped unless --rtm_mountain_lp.
//
// Not a test; never run by ctest.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "rt_mesh/asset/obj.h"
#include "rt_mesh/bake/parameterize.h"
#include "rt_mesh/cgal/regular_cgal.h"
#include "rt_mesh/core/mesh.h"
#include "rt_mesh/core/regular.h"
#include "rt_mesh/core/triangulation.h"
#include "rt_mesh/core/weights.h"

namespace {

enum class Kind { random, hex, mountain };

struct InputSpec {
  const char* name;
  Kind kind;
  std::size_t vertices;  // target size (mountain: its own)
  int lp_iterations;     // fixed iteration counts for the paper LP
  int margin_iterations; // and for the (much slower) margin LP
};

constexpr InputSpec kSpecs[] = {
    {"disk1k", Kind::random, 1000, 10, 3},
    {"disk10k", Kind::random, 10000, 2, 1},
    {"disk100k", Kind::random, 100000, 1, 1},
    {"hex1k", Kind::hex, 1000, 10, 3},
    {"hex10k", Kind::hex, 10000, 2, 1},
    {"hex100k", Kind::hex, 100000, 1, 1},
    {"mountain", Kind::mountain, 25600, 1, 1},
};
// The margin LP runs only on inputs up to this many vertices unless
// --rtm_margin_max_vertices=N says otherwise (see the header comment).
constexpr std::size_t kDefaultMarginMax = 20000;
// --rtm_margin_max_seconds=S (0: no limit).
double g_margin_max_seconds = 0;

struct Input {
  std::string error;  // non-empty: the input could not be built
  rtm::Triangulation2 t;
  rtm::TriangulationInfo info;
  std::vector<double> ones;       // uniform stress, one per interior edge
  std::vector<double> lift;       // lifting weights (input of the CGAL benchmark)
};

// A Delaunay disk: a ring of boundary points on the unit circle and about
// n - ring points inside, triangulated with zero weights; z is a bump.
// Kind::random: uniform random interior points (irregular degrees, some very
// small and skinny triangles). Kind::hex: a triangular lattice, jittered by 5 %
// of its spacing (well-shaped triangles, degree about 6).
rtm::Result<rtm::Mesh> delaunay_disk(Kind kind, std::size_t n, std::uint64_t seed) {
  const double pi = std::numbers::pi;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<rtm::Vec2> pts;
  pts.reserve(n + n / 10);
  auto add_ring = [&](double spacing) {
    const std::size_t ring = std::max<std::size_t>(8, std::lround(2.0 * pi / spacing));
    for (std::size_t k = 0; k < ring; ++k) {
      const double a = 2.0 * pi * double(k) / double(ring);
      pts.push_back({std::cos(a), std::sin(a)});
    }
  };
  if (kind == Kind::random) {
    const double spacing = std::sqrt(pi / double(n));
    add_ring(spacing);
    const double r_max = 1.0 - 0.5 * spacing;
    while (pts.size() < n) {
      const rtm::Vec2 p{u(rng), u(rng)};
      if (p.x * p.x + p.y * p.y < r_max * r_max) pts.push_back(p);
    }
  } else {
    const double a = std::sqrt(2.0 * pi / (std::sqrt(3.0) * double(n)));  // lattice spacing
    add_ring(a);
    const double r_max = 1.0 - 0.6 * a, dy = a * std::sqrt(3.0) / 2.0;
    const long rows = long(std::ceil(1.0 / dy)) + 1, cols = long(std::ceil(1.0 / a)) + 1;
    for (long r = -rows; r <= rows; ++r)
      for (long c = -cols; c <= cols; ++c) {
        rtm::Vec2 p{(double(c) + ((r & 1) ? 0.5 : 0.0)) * a, double(r) * dy};
        p.x += 0.05 * a * u(rng), p.y += 0.05 * a * u(rng);
        if (p.x * p.x + p.y * p.y < r_max * r_max) pts.push_back(p);
      }
  }
  const std::vector<double> zero(pts.size(), 0.0);
  rtm::RegularTriangulation rt = rtm::regular_triangulation(pts, zero);
  if (rt.hidden != 0)
    return rtm::make_error("Delaunay disk: " + std::to_string(rt.hidden) + " hidden points");
  rtm::Mesh mesh;
  mesh.positions.reserve(pts.size());
  for (const rtm::Vec2& p : pts)
    mesh.positions.push_back({p.x, p.y, 0.15 * std::sin(3.0 * p.x) * std::cos(2.0 * p.y)});
  mesh.triangles = std::move(rt.triangles);
  return mesh;
}

std::unique_ptr<Input> build_input(int which) {
  auto in = std::make_unique<Input>();
  const InputSpec& spec = kSpecs[which];
  std::optional<rtm::Result<rtm::Mesh>> mesh;
  if (spec.kind == Kind::mountain)
    mesh.emplace(rtm::load_obj(std::string(RTMESH_DATA_DIR) + "/mountain.obj"));
  else
    mesh.emplace(delaunay_disk(spec.kind, spec.vertices, 0x5eed0000u + spec.vertices));
  if (!*mesh) {
    in->error = std::string(spec.name) + ": " + mesh->error().message;
    return in;
  }
  auto map = rtm::tutte_disk(**mesh, rtm::EdgeWeighting::uniform);
  if (!map) {
    in->error = std::string(spec.name) + ": tutte_disk: " + map.error().message;
    return in;
  }
  in->t.points = std::move(map->uv);
  in->t.triangles = (*mesh)->triangles;
  auto info = rtm::analyze_triangulation(in->t);
  if (!info) {
    in->error = std::string(spec.name) + ": analyze_triangulation: " + info.error().message;
    return in;
  }
  in->info = std::move(*info);
  in->ones.assign(in->info.interior_edges.size(), 1.0);
  auto lift = rtm::lift_weights(in->t, in->info, in->ones);
  if (!lift) {
    in->error = std::string(spec.name) + ": lift_weights: " + lift.error().message;
    return in;
  }
  in->lift = std::move(*lift);
  return in;
}

// Inputs are built once, on first use (the 100k Tutte solve takes a while).
const Input& input(int which) {
  static std::mutex mutex;
  static std::map<int, std::unique_ptr<Input>> cache;
  std::lock_guard lock(mutex);
  auto& slot = cache[which];
  if (!slot) slot = build_input(which);
  return *slot;
}

struct Check {
  bool exact = false;
  double min_margin = 0;
  std::string detail;  // when not exact: what differed
};

// Rebuild with CGAL and compare with T (oriented triangles, up to rotation).
Check check_weights(const Input& in, const std::vector<double>& w) {
  Check c;
  if (w.size() != in.t.points.size()) {
    c.detail = "weights: wrong size";
    return c;
  }
  const rtm::RegularTriangulation rt = rtm::regular_triangulation(in.t.points, w);
  const rtm::TriangleComparison cmp = rtm::compare_triangles(in.info.triangles, rt.triangles);
  c.exact = cmp.exact() && rt.hidden == 0;
  const std::vector<double> m = rtm::edge_margins(in.t, in.info, w);
  c.min_margin = m.empty() ? 0.0 : *std::min_element(m.begin(), m.end());
  if (!c.exact) {
    const auto negative = std::count_if(m.begin(), m.end(), [](double v) { return v <= 0; });
    c.detail = "NOT EXACT: missing=" + std::to_string(cmp.missing) + " extra=" + std::to_string(cmp.extra) +
               " hidden=" + std::to_string(rt.hidden) + " rows<=0: " + std::to_string(negative);
  }
  return c;
}

void set_size_counters(benchmark::State& state, const Input& in) {
  const double n = double(in.t.points.size());
  state.counters["vertices"] = benchmark::Counter(n);
  state.counters["rows"] = benchmark::Counter(double(in.info.interior_edges.size()));
  state.counters["verts/s"] = benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate);
}

void set_check_counters(benchmark::State& state, const Check& c) {
  state.counters["exact"] = benchmark::Counter(c.exact ? 1.0 : 0.0);
  state.counters["min_margin"] = benchmark::Counter(c.min_margin);
  if (!c.detail.empty()) state.SetLabel(c.detail);
}

void bm_lp(benchmark::State& state, int which, rtm::LpObjective objective) {
  const Input& in = input(which);
  if (!in.error.empty()) {
    state.SkipWithError(in.error.c_str());
    return;
  }
  rtm::WeightOptions opts;
  opts.method = rtm::WeightMethod::lp;
  opts.objective = objective;
  opts.margin_max_seconds = g_margin_max_seconds;
  std::optional<rtm::Result<rtm::WeightResult>> r;
  for (auto _ : state) {
    r.emplace(rtm::lp_weights(in.t, in.info, opts));
    benchmark::DoNotOptimize(*r);
  }
  set_size_counters(state, in);
  if (!r || !*r) {
    state.SkipWithError(r ? ("lp_weights: " + (*r).error().message).c_str() : "no iteration");
    return;
  }
  const rtm::WeightResult& wr = **r;
  if (objective == rtm::LpObjective::margin) {
    state.counters["lp_value"] = benchmark::Counter(wr.margin_lp_value);
    state.counters["optimal"] = benchmark::Counter(wr.margin_optimal ? 1.0 : 0.0);
  }
  Check c;
  if (wr.regular)
    c = check_weights(in, wr.weights);
  else
    c.detail = "LP says not regular (" + std::to_string(wr.failed_edges.size()) + " failed edges)";
  set_check_counters(state, c);
}

void bm_lift(benchmark::State& state, int which) {
  const Input& in = input(which);
  if (!in.error.empty()) {
    state.SkipWithError(in.error.c_str());
    return;
  }
  std::optional<rtm::Result<std::vector<double>>> r;
  for (auto _ : state) {
    r.emplace(rtm::lift_weights(in.t, in.info, in.ones));
    benchmark::DoNotOptimize(*r);
  }
  set_size_counters(state, in);
  if (!r || !*r) {
    state.SkipWithError(r ? ("lift_weights: " + (*r).error().message).c_str() : "no iteration");
    return;
  }
  set_check_counters(state, check_weights(in, **r));
}

void bm_regular(benchmark::State& state, int which, bool cgal) {
  const Input& in = input(which);
  if (!in.error.empty()) {
    state.SkipWithError(in.error.c_str());
    return;
  }
  rtm::RegularTriangulation rt;
  for (auto _ : state) {
    rt = cgal ? rtm::cgal::regular_triangulation(in.t.points, in.lift) : rtm::regular_triangulation(in.t.points, in.lift);
    benchmark::DoNotOptimize(rt);
  }
  set_size_counters(state, in);
  const rtm::TriangleComparison cmp = rtm::compare_triangles(in.info.triangles, rt.triangles);
  const bool exact = cmp.exact() && rt.hidden == 0;
  state.counters["exact"] = benchmark::Counter(exact ? 1.0 : 0.0);
  if (!exact)
    state.SetLabel("NOT EXACT: missing=" + std::to_string(cmp.missing) + " extra=" + std::to_string(cmp.extra) +
                   " hidden=" + std::to_string(rt.hidden));
}

void bm_analyze(benchmark::State& state, int which) {
  const Input& in = input(which);
  if (!in.error.empty()) {
    state.SkipWithError(in.error.c_str());
    return;
  }
  bool ok = true;
  for (auto _ : state) {
    auto info = rtm::analyze_triangulation(in.t);
    ok = ok && info.ok();
    benchmark::DoNotOptimize(info);
  }
  set_size_counters(state, in);
  state.counters["valid"] = benchmark::Counter(ok ? 1.0 : 0.0);
}

}  // namespace

int main(int argc, char** argv) {
  // Our own flags, removed before Google Benchmark sees the arguments.
  std::size_t margin_max = kDefaultMarginMax;
  bool mountain_lp = false;
  int kept = 1;
  for (int a = 1; a < argc; ++a) {
    const char* flag = "--rtm_margin_max_vertices=";
    if (std::strncmp(argv[a], flag, std::strlen(flag)) == 0)
      margin_max = std::strtoull(argv[a] + std::strlen(flag), nullptr, 10);
    else if (std::strncmp(argv[a], "--rtm_margin_max_seconds=", 25) == 0)
      g_margin_max_seconds = std::strtod(argv[a] + 25, nullptr);
    else if (std::strcmp(argv[a], "--rtm_mountain_lp") == 0)
      mountain_lp = true;
    else
      argv[kept++] = argv[a];
  }
  argc = kept;

  // A skipped benchmark is still listed (as an error row), so the gap shows
  // in every output format.
  auto register_skipped = [](const std::string& name, const std::string& why) {
    benchmark::RegisterBenchmark(name.c_str(), [why](benchmark::State& state) {
      state.SkipWithError(why.c_str());
    })->Iterations(1);
  };

  constexpr int kInputs = int(std::size(kSpecs));
  for (int w = 0; w < kInputs; ++w) {
    const std::string n = kSpecs[w].name;
    const int it = kSpecs[w].lp_iterations;
    if (kSpecs[w].kind == Kind::mountain && !mountain_lp) {
      register_skipped("lp_paper/" + n, "skipped: about 22 s per solve; enable with --rtm_mountain_lp");
      continue;
    }
    benchmark::RegisterBenchmark(("lp_paper/" + n).c_str(), bm_lp, w, rtm::LpObjective::paper)
        ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(it);
  }
  for (int w = 0; w < kInputs; ++w) {
    const std::size_t v = kSpecs[w].vertices;
    if (kSpecs[w].kind == Kind::mountain && !mountain_lp) {
      register_skipped("lp_margin/" + std::string(kSpecs[w].name),
                       "skipped: LPs on mountain take many minutes; enable with --rtm_mountain_lp");
      continue;
    }
    if (v > margin_max) {
      register_skipped("lp_margin/" + std::string(kSpecs[w].name),
                       "skipped: above " + std::to_string(margin_max) +
                           " vertices one margin-LP solve is expected to take well over 10 minutes;"
                           " enable with --rtm_margin_max_vertices=N");
      continue;
    }
    const std::string n = kSpecs[w].name;
    const int it = kSpecs[w].margin_iterations;
    benchmark::RegisterBenchmark(("lp_margin/" + n).c_str(), bm_lp, w, rtm::LpObjective::margin)
        ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(it);
  }
  for (int w = 0; w < kInputs; ++w)
    benchmark::RegisterBenchmark(("lift/" + std::string(kSpecs[w].name)).c_str(), bm_lift, w)
        ->Unit(benchmark::kMillisecond)->UseRealTime();
  for (int w = 0; w < kInputs; ++w)
    benchmark::RegisterBenchmark(("regular/" + std::string(kSpecs[w].name)).c_str(), bm_regular, w, false)
        ->Unit(benchmark::kMillisecond)->UseRealTime();
  for (int w = 0; w < kInputs; ++w)
    benchmark::RegisterBenchmark(("regular_cgal/" + std::string(kSpecs[w].name)).c_str(), bm_regular, w, true)
        ->Unit(benchmark::kMillisecond)->UseRealTime();
  for (int w = 0; w < kInputs; ++w)
    benchmark::RegisterBenchmark(("analyze/" + std::string(kSpecs[w].name)).c_str(), bm_analyze, w)
        ->Unit(benchmark::kMillisecond)->UseRealTime();

  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
