// The runtime's own exact predicates and regular-triangulation kernel
// (core/predicates.h, core/regular.h) against CGAL's exact kernel and
// Regular_triangulation_2 (rt_mesh/cgal, the oracle): random and degenerate
// predicate cases, fresh triangulations of random and degenerate point sets,
// and random insertion/removal sequences with validate() after every batch.
//
// RTMESH_PREDICATE_CASES sets the predicate case count (default 10M; the
// sanitizer stages run fewer).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "rt_mesh/cgal/mesh_metrics.h"
#include "rt_mesh/cgal/regular_cgal.h"
#include "rt_mesh/core/predicates.h"
#include "rt_mesh/core/regular.h"
#include "rt_mesh/core/self_intersection.h"
#include "rt_mesh/core/triangulation.h"

namespace {

std::size_t predicate_cases() {
  if (const char* e = std::getenv("RTMESH_PREDICATE_CASES")) return std::size_t(std::strtoull(e, nullptr, 10));
  return 10'000'000;
}

float f32(double v) { return static_cast<float>(v); }

/// A generator of predicate inputs of many kinds: uniform, tiny, huge,
/// mixed exponents, co-circular, co-power-circular, collinear, snapped to a
/// coarse grid (exact ties), float32-rounded.
struct Cases {
  std::mt19937_64 rng{12345};
  std::uniform_real_distribution<double> u{-1, 1};
  double scale_of(int kind) {
    switch (kind % 5) {
      case 0: return 1;
      case 1: return std::ldexp(1.0, -60);  // tiny (weights ~2^-120: float32 normals)
      case 2: return std::ldexp(1.0, 60);   // huge (weights ~2^120, below float32's 2^128)
      case 3: return std::ldexp(1.0, int(rng() % 120) - 60);
      default: return 1e-3;
    }
  }
  rtm::Vec2 point(double s) { return {double(f32(u(rng) * s)), double(f32(u(rng) * s))}; }
  rtm::Vec2 grid(int g) { return {double(int(rng() % (2 * g + 1)) - g), double(int(rng() % (2 * g + 1)) - g)}; }
};

}  // namespace

TEST(Predicates, OrientationMatchesCgalOnRandomAndDegenerateCases) {
  Cases c;
  const std::size_t n = predicate_cases() / 2;
  std::size_t zeros = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const int kind = int(i % 7);
    rtm::Vec2 a, b, p;
    if (kind < 5) {
      const double s = c.scale_of(kind);
      a = c.point(s), b = c.point(s), p = c.point(s);
      if (i % 3 == 0) {  // on the line through a and b, rounded to float32
        const double t = c.u(c.rng) * 2;
        p = {double(f32(a.x + t * (b.x - a.x))), double(f32(a.y + t * (b.y - a.y)))};
      }
    } else if (kind == 5) {
      a = c.grid(4), b = c.grid(4), p = c.grid(4);  // many exact zeros
    } else {
      // mixed magnitudes: a tiny triangle far from the origin
      const double s = std::ldexp(1.0, int(c.rng() % 60));
      const rtm::Vec2 o = c.point(s);
      const double e = std::ldexp(1.0, -int(c.rng() % 40));
      a = {o.x + e * c.u(c.rng), o.y}, b = {o.x, o.y + e * c.u(c.rng)}, p = {o.x + e * c.u(c.rng), o.y + e * c.u(c.rng)};
    }
    const int mine = rtm::orientation(a, b, p), theirs = rtm::cgal::orientation(a, b, p);
    zeros += theirs == 0;
    ASSERT_EQ(mine, theirs) << "case " << i << ": (" << a.x << "," << a.y << ") (" << b.x << "," << b.y << ") ("
                            << p.x << "," << p.y << ")";
  }
  EXPECT_GT(zeros, n / 20) << "the degenerate cases must be degenerate";
}

TEST(Predicates, PowerTestMatchesCgalOnRandomAndDegenerateCases) {
  Cases c;
  const std::size_t n = predicate_cases() / 2;
  std::size_t zeros = 0, collinear_cases = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const int kind = int(i % 8);
    rtm::Vec2 p0, p1, p2, q;
    double w0, w1, w2, wq;
    if (kind < 5) {
      const double s = c.scale_of(kind);
      p0 = c.point(s), p1 = c.point(s), p2 = c.point(s), q = c.point(s);
      w0 = f32(c.u(c.rng) * s * s * 0.1), w1 = f32(c.u(c.rng) * s * s * 0.1), w2 = f32(c.u(c.rng) * s * s * 0.1),
      wq = f32(c.u(c.rng) * s * s * 0.1);
    } else if (kind == 5) {
      // co-circular (zero weights) on a grid: exact zeros
      const rtm::Vec2 pts[8] = {{5, 0}, {-5, 0}, {0, 5}, {0, -5}, {3, 4}, {-3, 4}, {3, -4}, {4, -3}};
      p0 = pts[c.rng() % 8], p1 = pts[c.rng() % 8], p2 = pts[c.rng() % 8], q = pts[c.rng() % 8];
      w0 = w1 = w2 = wq = 0;
    } else if (kind == 6) {
      // co-power-circular: q's weight set so that q lies on the orthocircle
      // exactly (small integers; the power of q is an integer)
      p0 = c.grid(6), p1 = c.grid(6), p2 = c.grid(6), q = c.grid(6);
      w0 = double(int(c.rng() % 9)), w1 = double(int(c.rng() % 9)), w2 = double(int(c.rng() % 9));
      // Power of q w.r.t. the orthocircle is linear in wq: find wq making it 0
      // when that is an integer, else random.
      const auto at = [&](double w) {
        const double x0 = p0.x - q.x, y0 = p0.y - q.y, x1 = p1.x - q.x, y1 = p1.y - q.y, x2 = p2.x - q.x,
                     y2 = p2.y - q.y;
        const double z0 = x0 * x0 + y0 * y0 - w0 + w, z1 = x1 * x1 + y1 * y1 - w1 + w, z2 = x2 * x2 + y2 * y2 - w2 + w;
        return x0 * (y1 * z2 - y2 * z1) - y0 * (x1 * z2 - x2 * z1) + z0 * (x1 * y2 - x2 * y1);
      };
      const double d0 = at(0), d1 = at(1) - d0;
      wq = d1 != 0 && std::fmod(-d0, d1) == 0 ? -d0 / d1 : double(int(c.rng() % 9));
    } else {
      // float32 weights near a tie, mixed magnitudes
      const double s = std::ldexp(1.0, int(c.rng() % 40) - 20);
      p0 = c.point(s), p1 = c.point(s), p2 = c.point(s), q = c.point(s);
      w0 = w1 = w2 = 0;
      wq = f32((q.x * q.x + q.y * q.y) * 1e-7);
    }
    if (rtm::cgal::orientation(p0, p1, p2) <= 0) {
      if (rtm::cgal::orientation(p0, p1, p2) == 0) {
        // Collinear: the three-point test on (p0, p1, q) when q is on their line too.
        if (!(p0 == p1) && rtm::cgal::orientation(p0, p1, q) == 0) {
          ++collinear_cases;
          ASSERT_EQ(rtm::power_test_collinear(p0, w0, p1, w1, q, wq), rtm::cgal::power_test_collinear(p0, w0, p1, w1, q, wq))
              << "collinear case " << i;
        }
        continue;
      }
      std::swap(p1, p2), std::swap(w1, w2);
    }
    const int mine = rtm::power_test(p0, w0, p1, w1, p2, w2, q, wq);
    const int theirs = rtm::cgal::power_test(p0, w0, p1, w1, p2, w2, q, wq);
    zeros += theirs == 0;
    ASSERT_EQ(mine, theirs) << "case " << i << " kind " << kind;
  }
  EXPECT_GT(zeros, n / 50) << "the degenerate cases must be degenerate";
  EXPECT_GT(collinear_cases, 1000u);
}

namespace {

std::vector<rtm::Tri> canon(std::vector<rtm::Tri> t) { return rtm::canonical_triangles(t); }

struct PointSet {
  std::vector<rtm::Vec2> p;
  std::vector<double> w;
};

/// Random point sets of several kinds: uniform weighted, a grid (co-circular
/// quadruples everywhere), a grid with random small weights, points on a
/// circle plus interior, clustered, with duplicates of position.
PointSet make_set(int kind, std::size_t n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1), uw(0, 1);
  PointSet s;
  switch (kind % 6) {
    case 0:
      for (std::size_t i = 0; i < n; ++i) s.p.push_back({f32(u(rng)), f32(u(rng))}), s.w.push_back(f32(uw(rng) * 0.05));
      break;
    case 1: {
      const int g = int(std::sqrt(double(n))) + 1;
      for (int i = 0; i < g; ++i)
        for (int j = 0; j < g; ++j) s.p.push_back({double(i), double(j)}), s.w.push_back(0);
      break;
    }
    case 2: {
      const int g = int(std::sqrt(double(n))) + 1;
      for (int i = 0; i < g; ++i)
        for (int j = 0; j < g; ++j) s.p.push_back({double(i), double(j)}), s.w.push_back(double(int(rng() % 3)) * 0.25);
      break;
    }
    case 3: {
      const std::size_t rim = n / 4;
      for (std::size_t i = 0; i < rim; ++i) {
        const double a = 6.283185307179586 * double(i) / double(rim);
        s.p.push_back({f32(std::cos(a)), f32(std::sin(a))}), s.w.push_back(0);
      }
      for (std::size_t i = rim; i < n; ++i) {
        double x, y;
        do x = u(rng), y = u(rng);
        while (x * x + y * y > 0.9);
        s.p.push_back({f32(x), f32(y)}), s.w.push_back(f32(uw(rng) * 0.02));
      }
      break;
    }
    case 4:
      for (std::size_t i = 0; i < n; ++i) {
        const double cx = double(int(rng() % 5)) * 0.3, cy = double(int(rng() % 5)) * 0.3;
        s.p.push_back({f32(cx + u(rng) * 1e-3), f32(cy + u(rng) * 1e-3)}), s.w.push_back(f32(uw(rng) * 1e-7));
      }
      break;
    default:  // duplicates of position with other weights
      for (std::size_t i = 0; i < n; ++i) {
        if (i > 0 && rng() % 5 == 0) {
          s.p.push_back(s.p[rng() % i]);
        } else {
          s.p.push_back({f32(u(rng)), f32(u(rng))});
        }
        s.w.push_back(f32(uw(rng) * 0.05));
      }
  }
  return s;
}

void expect_same(const PointSet& s, const std::vector<std::uint8_t>& keep, const rtm::DynamicRegular& rt,
                 const std::string& what) {
  std::vector<rtm::Vec2> p;
  std::vector<double> w;
  std::vector<std::uint32_t> ids;
  for (std::uint32_t i = 0; i < s.p.size(); ++i)
    if (keep[i]) p.push_back(s.p[i]), w.push_back(s.w[i]), ids.push_back(i);
  const rtm::RegularTriangulation ref = rtm::cgal::regular_triangulation(p, w, ids);
  std::vector<std::uint32_t> identity(s.p.size());
  for (std::uint32_t i = 0; i < identity.size(); ++i) identity[i] = i;
  std::vector<rtm::Tri> mine;
  rt.triangles(identity, mine);
  ASSERT_EQ(canon(mine), canon(ref.triangles)) << what;
  if (!ref.triangles.empty()) EXPECT_EQ(rt.hidden(), ref.hidden) << what;  // (fewer than 3 spanning points: no faces, hidden not counted)
}

}  // namespace

TEST(Kernel, FreshTriangulationsMatchCgal) {
  std::mt19937_64 rng(7);
  for (int kind = 0; kind < 6; ++kind)
    for (std::size_t n : {3u, 4u, 5u, 10u, 50u, 400u, 3000u}) {
      const PointSet s = make_set(kind, n, rng);
      rtm::DynamicRegular rt(s.p, s.w);
      std::vector<std::uint8_t> all(s.p.size(), 1);
      rt.assign(all);
      ASSERT_TRUE(rt.validate()) << rt.validate().error().message << " kind " << kind << " n " << n;
      expect_same(s, all, rt, "kind " + std::to_string(kind) + " n " + std::to_string(n));
      // The one-shot API is the same kernel.
      const auto one = rtm::regular_triangulation(s.p, s.w);
      std::vector<rtm::Tri> mine;
      std::vector<std::uint32_t> identity(s.p.size());
      for (std::uint32_t i = 0; i < identity.size(); ++i) identity[i] = i;
      rt.triangles(identity, mine);
      EXPECT_EQ(canon(one.triangles), canon(mine));
    }
}

TEST(Kernel, RandomInsertionsAndRemovalsMatchCgal) {
  std::mt19937_64 rng(11);
  for (int kind = 0; kind < 6; ++kind)
    for (std::size_t n : {8u, 60u, 500u}) {
      const PointSet s = make_set(kind, n, rng);
      const std::size_t m = s.p.size();
      rtm::DynamicRegular rt(s.p, s.w);
      std::vector<std::uint8_t> keep(m, 0);
      for (int step = 0; step < 60; ++step) {
        // Small and large steps, sometimes the hull, sometimes everything.
        const std::size_t flips = step % 10 == 9 ? m : 1 + rng() % std::max<std::size_t>(1, m / (step % 3 == 0 ? 2 : 20));
        for (std::size_t k = 0; k < flips; ++k) {
          const std::size_t i = rng() % m;
          keep[i] = !keep[i];
        }
        rt.assign(keep);
        const std::string what = "kind " + std::to_string(kind) + " n " + std::to_string(n) + " step " + std::to_string(step);
        ASSERT_TRUE(rt.validate()) << rt.validate().error().message << " " << what;
        expect_same(s, keep, rt, what);
      }
    }
}

// move(): every point to new coordinates and weights (small steps keep the
// faces and flip; large ones and degenerate sets rebuild), mixed with
// insertions and removals, against CGAL after every step.
TEST(Kernel, MovedPointsMatchCgalWhetherFlippedOrRebuilt) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(-1, 1);
  std::size_t kept = 0, rebuilt = 0;
  for (int kind = 0; kind < 6; ++kind)
    for (std::size_t n : {6u, 80u, 700u}) {
      PointSet s = make_set(kind, n, rng);
      const std::size_t m = s.p.size();
      rtm::DynamicRegular rt(s.p, s.w);
      std::vector<std::uint8_t> keep(m, 1);
      rt.assign(keep);
      for (int step = 0; step < 40; ++step) {
        // Step sizes from 1e-6 to 0.1 of the set's extent; weights likewise.
        const double size = std::ldexp(1.0, -int(rng() % 20)) * (kind == 4 ? 1e-3 : 0.1);
        for (std::size_t i = 0; i < m; ++i) {
          if (kind == 2 && i < m / 2) continue;  // some points stay put (followers)
          s.p[i] = {double(f32(s.p[i].x + size * u(rng))), double(f32(s.p[i].y + size * u(rng)))};
          s.w[i] = double(f32(s.w[i] + 0.05 * size * u(rng)));
        }
        if (kind == 5 && step % 7 == 3) s.p[rng() % m] = s.p[rng() % m];  // a duplicate position
        (rt.move(s.p, s.w) ? kept : rebuilt) += 1;
        const std::string what = "kind " + std::to_string(kind) + " n " + std::to_string(n) + " step " + std::to_string(step);
        ASSERT_TRUE(rt.validate()) << rt.validate().error().message << " " << what;
        expect_same(s, keep, rt, what + " (moved)");
        if (step % 4 == 1) {  // a few points leave and come, as a morph's fades do
          for (std::size_t k = 0; k < 1 + m / 30; ++k) {
            const std::size_t i = rng() % m;
            keep[i] = !keep[i];
          }
          rt.assign(keep);
          ASSERT_TRUE(rt.validate()) << rt.validate().error().message << " " << what;
          expect_same(s, keep, rt, what + " (fades)");
        }
      }
    }
  EXPECT_GT(kept, 100u) << "small moves should keep the faces";
  EXPECT_GT(rebuilt, 10u) << "large moves and duplicates should rebuild";
  RecordProperty("kept", int(kept));
  RecordProperty("rebuilt", int(rebuilt));
}

TEST(Kernel, SeedFromATriangulationAndRemoveEveryPointInTurn) {
  std::mt19937_64 rng(3);
  for (int kind : {0, 3}) {
    PointSet s = make_set(kind, 800, rng);
    {  // keep only the points that are vertices: the seed is a triangulation of all of them
      const auto all = rtm::cgal::regular_triangulation(s.p, s.w);
      std::vector<std::uint8_t> used(s.p.size(), 0);
      for (const auto& t : all.triangles)
        for (auto v : t) used[v] = 1;
      PointSet kept;
      for (std::size_t i = 0; i < s.p.size(); ++i)
        if (used[i]) kept.p.push_back(s.p[i]), kept.w.push_back(s.w[i]);
      s = kept;
    }
    const auto full = rtm::cgal::regular_triangulation(s.p, s.w);
    ASSERT_EQ(full.hidden, 0u);
    rtm::DynamicRegular rt(s.p, s.w);
    ASSERT_TRUE(rt.seed(full.triangles)) << rt.seed(full.triangles).error().message;
    ASSERT_TRUE(rt.validate());
    std::vector<std::uint8_t> keep(s.p.size(), 1);
    expect_same(s, keep, rt, "seed");
    std::vector<std::uint32_t> order(s.p.size());
    for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
    std::shuffle(order.begin(), order.end(), rng);
    for (std::size_t k = 0; k + 3 < order.size(); ++k) {
      rt.remove(order[k]);
      keep[order[k]] = 0;
      if (k % 97 == 0) {
        ASSERT_TRUE(rt.validate()) << rt.validate().error().message << " after " << k;
        expect_same(s, keep, rt, "removal " + std::to_string(k));
      }
    }
  }
}

TEST(Kernel, SeedRefusesWhatIsNotTheRegularTriangulation) {
  // A square split by the wrong diagonal for zero weights on a non-square
  // rhombus is not locally regular.
  const std::vector<rtm::Vec2> p = {{0, 0}, {2, -1}, {4, 0}, {2, 1}};
  const std::vector<double> w = {0, 0, 0, 0};
  rtm::DynamicRegular rt(p, w);
  const std::vector<rtm::Tri> wrong = {{0, 1, 2}, {0, 2, 3}};
  const auto s = rt.seed(wrong);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("not locally regular"), std::string::npos) << s.error().message;
  const std::vector<rtm::Tri> right = {{0, 1, 3}, {1, 2, 3}};
  EXPECT_TRUE(rt.seed(right));
  const std::vector<rtm::Tri> cw = {{0, 3, 1}, {1, 3, 2}};
  EXPECT_FALSE(rt.seed(cw));
}

// core/self_intersection.h (the morph bake's crumple score, no CGAL)
// against CGAL's Polygon_mesh_processing::self_intersections.

namespace {

/// A flat n x n grid sheet through `origin` spanned by u and v, appended.
void add_sheet(std::vector<rtm::Vec3>& p, std::vector<rtm::Tri>& t, rtm::Vec3 origin, rtm::Vec3 u, rtm::Vec3 v, int n) {
  const auto base = std::uint32_t(p.size());
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) p.push_back(origin + u * (double(i) / n) + v * (double(j) / n));
  auto id = [&](int i, int j) { return base + std::uint32_t(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      t.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      t.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
}

}  // namespace

TEST(SelfIntersection, RandomSoupCountsWhatCgalCounts) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1), small(-0.06, 0.06);
  std::vector<rtm::Vec3> p;
  std::vector<rtm::Tri> t;
  for (int f = 0; f < 1500; ++f) {  // general position
    const rtm::Vec3 c{u(rng), u(rng), u(rng)};
    for (int k = 0; k < 3; ++k) p.push_back(c + rtm::Vec3{small(rng), small(rng), small(rng)});
    t.push_back({std::uint32_t(3 * f), std::uint32_t(3 * f + 1), std::uint32_t(3 * f + 2)});
  }
  for (int f = 0; f < 300; ++f) {  // all in the plane z = 0.5: coplanar pairs
    const auto b = std::uint32_t(p.size());
    const rtm::Vec3 c{u(rng), u(rng), 0.5};
    for (int k = 0; k < 3; ++k) p.push_back(c + rtm::Vec3{small(rng), small(rng), 0});
    t.push_back({b, b + 1, b + 2});
  }
  const std::size_t ours = rtm::self_intersecting_faces(p, t);
  EXPECT_GT(ours, 300u);  // the case is not empty
  EXPECT_EQ(ours, rtm::cgal::self_intersecting_faces(p, t));
}

TEST(SelfIntersection, SheetsCrossingCountTheCrossingFacesOnly) {
  std::vector<rtm::Vec3> p;
  std::vector<rtm::Tri> t;
  add_sheet(p, t, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 20);
  EXPECT_EQ(rtm::self_intersecting_faces(p, t), 0u);  // neighbours share vertices: not counted
  add_sheet(p, t, {0.013, 0.2, -0.3}, {0.9, 0.05, 0.6}, {0.02, 0.7, 0.01}, 17);  // cuts through the first
  const std::size_t ours = rtm::self_intersecting_faces(p, t);
  EXPECT_GT(ours, 40u);
  EXPECT_EQ(ours, rtm::cgal::self_intersecting_faces(p, t));
  // Out-of-range ids are skipped, not read.
  t.push_back({0, 1, std::uint32_t(p.size())});
  EXPECT_EQ(rtm::self_intersecting_faces(p, t), ours);
}

TEST(SelfIntersection, FanThroughItsNeighbourCountsLikeCgal) {
  // Two faces around one vertex, the second's far edge through the first.
  const std::vector<rtm::Vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.3, 0.3, -0.5}, {0.3, 0.3, 0.5}};
  const std::vector<rtm::Tri> t = {{0, 1, 2}, {0, 3, 4}};
  EXPECT_EQ(rtm::self_intersecting_faces(p, t), 2u);
  EXPECT_EQ(rtm::cgal::self_intersecting_faces(p, t), 2u);
  const std::vector<rtm::Vec3> q = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-0.3, -0.3, -0.5}, {-0.3, 0.3, 0.5}};
  EXPECT_EQ(rtm::self_intersecting_faces(q, t), 0u);  // meets the first only at the shared vertex
  EXPECT_EQ(rtm::cgal::self_intersecting_faces(q, t), 0u);
}
