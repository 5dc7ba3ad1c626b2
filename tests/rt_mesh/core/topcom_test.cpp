// Regularity verdicts cross-checked against TOPCOM (topcom-checkregularity).
//
// Random triangulations (Delaunay, then random edge flips, so many of them are
// not regular) over integer points: in convex position, random in a square,
// and on nested polygons. TOPCOM decides regularity in exact rational
// arithmetic; rtm::regularize() must reach the same verdict with every method,
// its weights must rebuild the input exactly, and a non-regular verdict must
// name interior edges. Plus the classic six-point non-regular example.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iterator>
#include <map>
#include <numbers>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "rt_mesh/core/predicates.h"
#include "rt_mesh/core/regular.h"
#include "rt_mesh/core/triangulation.h"
#include "rt_mesh/core/weights.h"

namespace {

using rtm::Tri;
using rtm::Triangulation2;
using rtm::Vec2;
using Edge = std::pair<std::uint32_t, std::uint32_t>;  // first < second

constexpr const char* kTopcom = "/usr/bin/topcom-checkregularity";

Edge make_edge(std::uint32_t a, std::uint32_t b) { return {std::min(a, b), std::max(a, b)}; }

// ---------------------------------------------------------------------------
// TOPCOM
// ---------------------------------------------------------------------------

// The point configuration in homogeneous coordinates, no symmetries, then the
// triangulation: the input format of topcom-checkregularity.
std::string topcom_input(const Triangulation2& t) {
  std::string s = "[";
  for (std::size_t i = 0; i < t.points.size(); ++i) {
    s += i > 0 ? ",[" : "[";
    s += std::to_string(std::llround(t.points[i].x));
    s += ',';
    s += std::to_string(std::llround(t.points[i].y));
    s += ",1]";
  }
  s += "]\n[]\n{";
  for (std::size_t i = 0; i < t.triangles.size(); ++i) {
    const Tri& tri = t.triangles[i];
    s += i > 0 ? ",{" : "{";
    s += std::to_string(tri[0]);
    s += ',';
    s += std::to_string(tri[1]);
    s += ',';
    s += std::to_string(tri[2]);
    s += '}';
  }
  s += "}\n";
  return s;
}

enum class Verdict { regular, non_regular };

// TOPCOM's verdict, or nullopt if it could not be run or said neither.
std::optional<Verdict> topcom_verdict(const Triangulation2& t) {
  char path[] = "/tmp/rtmesh_topcom_XXXXXX";
  const int fd = mkstemp(path);
  if (fd < 0) return std::nullopt;
  const std::string input = topcom_input(t);
  const bool written = write(fd, input.data(), input.size()) == static_cast<ssize_t>(input.size());
  close(fd);

  std::string output;
  if (written) {
    const std::string command = std::string(kTopcom) + " < " + path + " 2>/dev/null";
    if (FILE* pipe = popen(command.c_str(), "r")) {
      std::array<char, 4096> buffer{};
      std::size_t got = 0;
      while ((got = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) output.append(buffer.data(), got);
      pclose(pipe);
    }
  }
  std::remove(path);

  if (output.find("is non-regular.") != std::string::npos) return Verdict::non_regular;
  if (output.find("is regular.") != std::string::npos) return Verdict::regular;
  return std::nullopt;
}

// ---------------------------------------------------------------------------
// Triangulations
// ---------------------------------------------------------------------------

std::int64_t cross(Vec2 o, Vec2 a, Vec2 b) {  // exact for the integer coordinates used here
  const auto ax = static_cast<std::int64_t>(a.x - o.x), ay = static_cast<std::int64_t>(a.y - o.y);
  const auto bx = static_cast<std::int64_t>(b.x - o.x), by = static_cast<std::int64_t>(b.y - o.y);
  return ax * by - ay * bx;
}

// The vertices of the convex hull in strictly convex position (collinear points
// dropped), counter-clockwise; Andrew's monotone chain. Duplicates collapse.
std::vector<Vec2> strict_hull(std::vector<Vec2> p) {
  std::sort(p.begin(), p.end(), [](Vec2 a, Vec2 b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  p.erase(std::unique(p.begin(), p.end(), [](Vec2 a, Vec2 b) { return a.x == b.x && a.y == b.y; }), p.end());
  if (p.size() < 3) return p;
  std::vector<Vec2> hull(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {  // lower chain
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, lower = k + 1; i-- > 0;) {  // upper chain
    while (k >= lower && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  hull.resize(k - 1);
  return hull;
}

// n integer points in strictly convex position, rounded from random angles on
// a large ellipse; points that rounding pushes off the strict hull are dropped
// and replaced until n remain.
std::vector<Vec2> convex_points(std::size_t n, std::mt19937& rng) {
  std::uniform_real_distribution<double> angle(0.0, 2 * std::numbers::pi);
  std::uniform_real_distribution<double> axis(0.5e6, 1.0e6);
  const double a = axis(rng), b = axis(rng);
  std::vector<Vec2> points;
  while (points.size() < n) {
    const double phi = angle(rng);
    points.push_back({std::round(a * std::cos(phi)), std::round(b * std::sin(phi))});
    points = strict_hull(std::move(points));
  }
  std::shuffle(points.begin(), points.end(), rng);  // hull order must not matter
  return points;
}

// n distinct random integer points in [-1000, 1000]^2.
std::vector<Vec2> square_points(std::size_t n, std::mt19937& rng) {
  std::uniform_int_distribution<int> coordinate(-1000, 1000);
  std::set<std::pair<int, int>> seen;
  std::vector<Vec2> points;
  while (points.size() < n) {
    const int x = coordinate(rng), y = coordinate(rng);
    if (seen.emplace(x, y).second) points.push_back({double(x), double(y)});
  }
  return points;
}

// n distinct integer points on up to five nested, slightly rotated polygons
// (m corners each, jittered), the rest random near the centre: the
// configuration behind the "mother of all examples", where flips between two
// rings produce non-regular twists. Random points in a square rarely do.
std::vector<Vec2> ring_points(std::size_t n, std::mt19937& rng) {
  const int m = std::uniform_int_distribution<int>(3, std::clamp(static_cast<int>(n) / 2, 3, 6))(rng);
  const std::size_t rings = std::max<std::size_t>(1, std::min<std::size_t>(n / m, 5));
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::set<std::pair<int, int>> seen;
  std::vector<Vec2> points;
  auto add = [&](double x, double y) {
    const int xi = static_cast<int>(std::lround(x)), yi = static_cast<int>(std::lround(y));
    if (points.size() < n && seen.emplace(xi, yi).second) points.push_back({double(xi), double(yi)});
  };
  double radius = 100000, rotation = 0;
  for (std::size_t r = 0; r < rings; ++r) {
    for (int c = 0; c < m; ++c) {
      const double phi = rotation + 2 * std::numbers::pi * (c + 0.1 * unit(rng)) / m;
      add(radius * std::cos(phi), radius * std::sin(phi));
    }
    radius *= 0.7 + 0.1 * unit(rng);
    rotation += 0.3 * unit(rng) / m;
  }
  while (points.size() < n) add(radius * unit(rng), radius * unit(rng));
  return points;
}

Triangulation2 delaunay(std::vector<Vec2> points) {
  const std::vector<double> zero(points.size(), 0.0);
  rtm::RegularTriangulation dt = rtm::regular_triangulation(points, zero);
  return {std::move(points), std::move(dt.triangles)};
}

// Every edge with the triangles (indices) on it.
std::map<Edge, std::vector<std::size_t>> edge_triangles(const Triangulation2& t) {
  std::map<Edge, std::vector<std::size_t>> edges;
  for (std::size_t f = 0; f < t.triangles.size(); ++f)
    for (int c = 0; c < 3; ++c) edges[make_edge(t.triangles[f][c], t.triangles[f][(c + 1) % 3])].push_back(f);
  return edges;
}

std::set<Edge> interior_edges(const Triangulation2& t) {
  std::set<Edge> out;
  for (const auto& [edge, faces] : edge_triangles(t))
    if (faces.size() == 2) out.insert(edge);
  return out;
}

// The vertex of triangle `tri` opposite its edge `e`.
std::uint32_t opposite(const Tri& tri, Edge e) {
  for (std::uint32_t v : tri)
    if (v != e.first && v != e.second) return v;
  return tri[0];
}

// The vertex after `from` in counter-clockwise triangle `tri`.
std::uint32_t next_ccw(const Tri& tri, std::uint32_t from) {
  for (int c = 0; c < 3; ++c)
    if (tri[c] == from) return tri[(c + 1) % 3];
  return tri[0];
}

// An interior edge whose quadrilateral i, j, l, k (counter-clockwise, from the
// triangles (i, j, k) and (l, k, j)) is strictly convex, so it can be flipped.
struct Flip {
  std::size_t left, right;  // triangle indices
  std::uint32_t i, j, k, l;
  bool locally_delaunay;    // l outside the circumcircle of (i, j, k)
};

std::vector<Flip> flippable_edges(const Triangulation2& t) {
  std::vector<Flip> out;
  const auto& p = t.points;
  for (const auto& [e, faces] : edge_triangles(t)) {
    if (faces.size() != 2) continue;
    const Tri& left = t.triangles[faces[0]];
    const std::uint32_t i = opposite(left, e), j = next_ccw(left, i), k = next_ccw(left, j);
    const std::uint32_t l = opposite(t.triangles[faces[1]], e);
    if (rtm::orientation(p[i], p[j], p[l]) <= 0 || rtm::orientation(p[l], p[k], p[i]) <= 0) continue;
    const bool delaunay = rtm::power_test(p[i], 0, p[j], 0, p[k], 0, p[l], 0) > 0;
    out.push_back({faces[0], faces[1], i, j, k, l, delaunay});
  }
  return out;
}

// Flips `count` random flippable edges; the triangles stay counter-clockwise.
// With probability `away` a step picks among the locally Delaunay edges, so
// the walk drifts away from the Delaunay triangulation (towards the twisted,
// non-regular ones) instead of diffusing around it. Returns the flips done.
int random_flips(Triangulation2& t, int count, double away, std::mt19937& rng) {
  std::bernoulli_distribution drift(away);
  int done = 0;
  for (; done < count; ++done) {
    std::vector<Flip> candidates = flippable_edges(t);
    if (drift(rng)) {
      std::vector<Flip> delaunay;
      std::copy_if(candidates.begin(), candidates.end(), std::back_inserter(delaunay),
                   [](const Flip& f) { return f.locally_delaunay; });
      if (!delaunay.empty()) candidates = std::move(delaunay);
    }
    if (candidates.empty()) break;
    const Flip& f = candidates[std::uniform_int_distribution<std::size_t>(0, candidates.size() - 1)(rng)];
    t.triangles[f.left] = {f.i, f.j, f.l};
    t.triangles[f.right] = {f.i, f.l, f.k};
  }
  return done;
}

// ---------------------------------------------------------------------------
// The checks
// ---------------------------------------------------------------------------

struct Method {
  const char* name;
  rtm::WeightOptions options;
};

std::vector<Method> methods() {
  rtm::WeightOptions automatic;
  rtm::WeightOptions paper;
  paper.method = rtm::WeightMethod::lp;
  paper.objective = rtm::LpObjective::paper;
  rtm::WeightOptions margin = paper;
  margin.objective = rtm::LpObjective::margin;
  return {{"automatic", automatic}, {"lp-paper", paper}, {"lp-margin", margin}};
}

std::string describe(const std::vector<rtm::FailedEdge>& edges) {
  std::string s;
  for (const auto& e : edges) s += " (" + std::to_string(e.a) + "," + std::to_string(e.b) + ")";
  return s;
}

// Runs every method on t and checks it against `expected`. Returns the
// results that came back (for callers that look at the failed edges).
std::vector<std::pair<const char*, rtm::WeightResult>> check_against(const Triangulation2& t, Verdict expected) {
  const std::set<Edge> interior = interior_edges(t);
  std::vector<std::pair<const char*, rtm::WeightResult>> results;
  for (const Method& m : methods()) {
    SCOPED_TRACE(m.name);
    auto r = rtm::regularize(t, m.options);
    EXPECT_TRUE(r.ok()) << r.error().message;
    if (!r) continue;
    EXPECT_EQ(r->regular, expected == Verdict::regular)
        << "TOPCOM says " << (expected == Verdict::regular ? "regular" : "non-regular") << "; failed edges:"
        << describe(r->failed_edges);
    if (r->regular) {
      EXPECT_EQ(r->weights.size(), t.points.size());
      if (r->weights.size() == t.points.size()) {
        const rtm::RegularTriangulation rebuilt = rtm::regular_triangulation(t.points, r->weights);
        const rtm::TriangleComparison cmp = rtm::compare_triangles(t.triangles, rebuilt.triangles);
        EXPECT_TRUE(cmp.exact()) << "weights from " << r->method << ": " << cmp.missing << " missing, "
                                 << cmp.extra << " extra triangles";
        EXPECT_EQ(rebuilt.hidden, 0u);
      }
    } else {
      EXPECT_FALSE(r->failed_edges.empty());
      for (const rtm::FailedEdge& e : r->failed_edges) {
        EXPECT_LT(e.a, e.b);
        EXPECT_TRUE(interior.contains(make_edge(e.a, e.b)))
            << "failed edge (" << e.a << "," << e.b << ") is not an interior edge";
      }
    }
    results.emplace_back(m.name, std::move(r).value());
  }
  return results;
}

bool topcom_available() { return std::filesystem::exists(kTopcom); }

std::set<Edge> failed_edge_set(const rtm::WeightResult& r) {
  std::set<Edge> out;
  for (const auto& e : r.failed_edges) out.insert(make_edge(e.a, e.b));
  return out;
}

// ---------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------

// The six-point "mother of all examples": an outer triangle 0,1,2 around an
// inner one 3,4,5. Twisting the three quadrilaterals between them the same way
// round gives a triangulation that no lifting makes convex.
const std::vector<Vec2> kMotherPoints{{0, 0}, {4, 0}, {2, 4}, {1, 1}, {3, 1}, {2, 3}};

TEST(Topcom, MotherOfAllExamplesIsNonRegularInBothTwists) {
  if (!topcom_available()) GTEST_SKIP() << kTopcom << " not found (Debian package topcom)";
  struct Twist {
    std::vector<Tri> triangles;
    std::set<Edge> twisted;
  };
  const Twist twists[] = {
      {{{0, 1, 4}, {0, 4, 3}, {1, 2, 5}, {1, 5, 4}, {2, 0, 3}, {2, 3, 5}, {3, 4, 5}}, {{0, 4}, {1, 5}, {2, 3}}},
      {{{0, 1, 3}, {1, 4, 3}, {1, 2, 4}, {2, 5, 4}, {2, 0, 5}, {0, 3, 5}, {3, 4, 5}}, {{1, 3}, {2, 4}, {0, 5}}},
  };
  for (const Twist& twist : twists) {
    const Triangulation2 t{kMotherPoints, twist.triangles};
    SCOPED_TRACE(topcom_input(t));
    ASSERT_TRUE(rtm::validate_triangulation(t).ok());
    EXPECT_EQ(topcom_verdict(t), Verdict::non_regular);
    const auto results = check_against(t, Verdict::non_regular);
    EXPECT_EQ(results.size(), methods().size());
    for (const auto& [name, r] : results)
      EXPECT_EQ(failed_edge_set(r), twist.twisted) << name << ": failed edges:" << describe(r.failed_edges);
  }
}

TEST(Topcom, MotherOfAllExamplesUntwistedIsRegular) {
  if (!topcom_available()) GTEST_SKIP() << kTopcom << " not found (Debian package topcom)";
  const Triangulation2 t = delaunay(kMotherPoints);
  SCOPED_TRACE(topcom_input(t));
  ASSERT_TRUE(rtm::validate_triangulation(t).ok());
  EXPECT_EQ(t.triangles.size(), 7u);
  EXPECT_EQ(topcom_verdict(t), Verdict::regular);
  check_against(t, Verdict::regular);
}

// How the points of a case are placed.
enum class Placement { convex, square, rings };
constexpr Placement kPlacements[] = {Placement::convex, Placement::square, Placement::rings};
constexpr const char* kPlacementNames[] = {"convex", "square", "rings"};

std::vector<Vec2> place_points(Placement placement, std::size_t n, std::mt19937& rng) {
  switch (placement) {
    case Placement::convex: return convex_points(n, rng);
    case Placement::square: return square_points(n, rng);
    case Placement::rings: return ring_points(n, rng);
  }
  return {};
}

// Cases of one size range, `per_placement` of each placement (or, with
// `only` >= 0, `per_placement` cases of that placement alone).
struct Bucket {
  std::size_t lo, hi;
  int per_placement;
  int only = -1;  // index into kPlacements, or -1 for all three
  std::array<int, 3> regular{}, non_regular{};  // per placement
};

struct Tally {
  int cases = 0, regular = 0, non_regular = 0;
};

// Builds each bucket's cases (Delaunay, then a random number of random flips
// drifting away from it), asks TOPCOM, checks every method against it, and
// prints the summary. Points in convex position only ever give regular
// triangulations (every triangulation of a convex polygon is regular); the
// non-regular ones come from interior points, most often from nested rings.
Tally run_random_cases(std::vector<Bucket>& buckets, std::uint32_t seed) {
  std::mt19937 rng(seed);
  Tally tally;
  for (Bucket& bucket : buckets) {
    const int count = bucket.only >= 0 ? bucket.per_placement : 3 * bucket.per_placement;
    for (int c = 0; c < count; ++c) {
      const int kind = bucket.only >= 0 ? bucket.only : c % 3;
      const std::size_t n = std::uniform_int_distribution<std::size_t>(bucket.lo, bucket.hi)(rng);
      Triangulation2 t = delaunay(place_points(kPlacements[kind], n, rng));
      const int wanted = std::uniform_int_distribution<int>(static_cast<int>(n) / 2, 6 * static_cast<int>(n))(rng);
      const int flips = random_flips(t, wanted, 0.8, rng);

      SCOPED_TRACE("case " + std::to_string(tally.cases) + ": " + std::to_string(n) + " points, " +
                   kPlacementNames[kind] + ", " + std::to_string(flips) + " flips" +
                   (n <= 30 ? "\nTOPCOM input:\n" + topcom_input(t) : std::string()));
      EXPECT_TRUE(rtm::validate_triangulation(t).ok());
      const auto started = std::chrono::steady_clock::now();
      const std::optional<Verdict> reference = topcom_verdict(t);
      if (n > 100)
        std::printf("[topcom]   case %d: %zu points (%s): TOPCOM %.1f s\n", tally.cases, n, kPlacementNames[kind],
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
      EXPECT_TRUE(reference.has_value()) << "topcom-checkregularity gave no verdict";
      if (!reference) continue;
      check_against(t, *reference);

      ++tally.cases;
      if (*reference == Verdict::regular) {
        ++tally.regular;
        ++bucket.regular[kind];
      } else {
        ++tally.non_regular;
        ++bucket.non_regular[kind];
      }
    }
  }

  std::printf("[topcom] %d cases: %d regular, %d non-regular (TOPCOM's verdicts; regular/non-regular per placement)\n",
              tally.cases, tally.regular, tally.non_regular);
  for (const Bucket& b : buckets) {
    std::printf("[topcom]   n %3zu..%3zu:", b.lo, b.hi);
    for (int kind = 0; kind < 3; ++kind)
      std::printf("  %s %2d/%2d", kPlacementNames[kind], b.regular[kind], b.non_regular[kind]);
    std::printf("\n");
  }
  return tally;
}

// TOPCOM preprocesses all n^3/6 simplices, which grows like n^4 in time
// (about 7 s and 0.4 GB at n = 100, 46 s and 2 GB at n = 150), so the default
// run stops at 80 points. Most cases have 11..30 points, where both verdicts
// are common; with 6..10 points almost every triangulation is regular.
TEST(Topcom, RandomFlippedTriangulationsAgreeWithTopcom) {
  if (!topcom_available()) GTEST_SKIP() << kTopcom << " not found (Debian package topcom)";
  std::vector<Bucket> buckets{{6, 10, 12}, {11, 30, 45}, {31, 50, 5}, {51, 80, 1}};
  const Tally tally = run_random_cases(buckets, 20240611);
  EXPECT_GE(tally.regular, tally.cases / 5) << "too few regular cases for a meaningful comparison";
  EXPECT_GE(tally.non_regular, tally.cases / 5) << "too few non-regular cases for a meaningful comparison";
}

// 101..200 points. TOPCOM's options do not help here: checkregularity
// always builds the chirotope and the incidences of all n^3/6 simplices
// before the LP (the LP itself is 0.1 s at n = 100); --memopt, --soplex and
// --noextensioncheck changed nothing (4.4-6.6 s at n = 100, noise). Measured
// one topcom-checkregularity run on this 2-core machine (shared, loaded), n
// points in convex position, time and peak memory: 100: 4.6 s, 0.38 GB; 120:
// 9.4 s, 0.76 GB; 150: 24 s, 2.1 GB; 180: 95 s, 4.3 GB; so 200 would be about
// 2.5 min and 6.5 GB (n^4). Nested rings (many nearly collinear points) cost
// TOPCOM far more: 93 s at 123 points, 77 s at 143, against 12 s for 106
// random points in a square. Three square cases near 120, 150 and 170
// points took 27 s, 77 s and 95 s for TOPCOM (load average 3.7; all three
// non-regular, every method agreeing); the CI test keeps the 150 one and a
// convex (regular) one near 120. 101..200 points of all three placements stays
// opt-in (--gtest_also_run_disabled_tests).
TEST(Topcom, LargeRandomFlippedTriangulationsAgreeWithTopcom) {
  if (!topcom_available()) GTEST_SKIP() << kTopcom << " not found (Debian package topcom)";
  // Kept to two cases for CI time: a convex one near 120 points (always
  // regular: the weights must rebuild it) and a square one near 150 (random
  // flips: non-regular in the measured runs). The 170-point case (95 s,
  // 4.3 GB for TOPCOM) is only in the DISABLED_ test below.
  std::vector<Bucket> buckets{{118, 122, 1, 0}, {148, 152, 1, 1}};
  const Tally tally = run_random_cases(buckets, 20240613);
  EXPECT_EQ(tally.cases, 2);
  EXPECT_GE(tally.regular, 1) << "the convex case is regular";
}

TEST(Topcom, DISABLED_LargeRandomFlippedTriangulationsAllPlacementsAgreeWithTopcom) {
  if (!topcom_available()) GTEST_SKIP() << kTopcom << " not found (Debian package topcom)";
  std::vector<Bucket> buckets{{101, 200, 1}};
  run_random_cases(buckets, 20240612);
}

}  // namespace
