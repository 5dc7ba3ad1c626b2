// Exact predicates (core/predicates.h): a double evaluation with a bound on
// its rounding error, then exact expansion arithmetic (expansion.h) for the
// few cases the bound cannot decide.
//
// Error bounds. eps = 2^-53. Every input difference is one rounding, every
// product and sum one more; the bounds below take each computed term's
// relative error from the roundings it went through and are rounded up
// generously (a factor of ~4 over the first-order analysis), since a wider
// filter only sends a few more cases to the exact path:
//  - orientation: det = (ax-cx)(by-cy) - (ay-cy)(bx-cx) errs by at most
//    (3 eps + 16 eps^2) (|l| + |r|) (Shewchuk's ccwerrboundA); we use 8 eps.
//  - power test: with d = p - q and z = |d|^2 - (w - wq) per row, each z errs
//    by at most ~6 eps m (m = |d|^2 + |w| + |wq|), each 2x2 minor by ~4 eps
//    of its permanent, and the 3x3 sum adds ~3 eps: 13 eps of
//    sum(m_i * minor permanent_i); we use 64 eps.
//  - collinear power test: ~9 eps of its permanent; we use 32 eps.
// Below kTiny the bound itself could underflow: those cases go exact too.
#include "rt_mesh/core/predicates.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include "expansion.h"

namespace rtm {
namespace {

using predicates_detail::kEps;
using predicates_detail::kTiny;
constexpr double kCollinearBound = 32 * kEps;

std::atomic<unsigned long long> g_orient_exact{0}, g_power_exact{0};

// ---- exact evaluations from the raw coordinates (no rounded differences)

/// det |ax ay 1; bx by 1; cx cy 1| as an expansion (12 terms at most).
int orient_expansion(Vec2 a, Vec2 b, Vec2 c, double* out) {
  // ax*by - ay*bx + bx*cy - by*cx + cx*ay - cy*ax
  double t[12];
  exact::two_product(a.x, b.y, t[1], t[0]);
  exact::two_product(-a.y, b.x, t[3], t[2]);
  exact::two_product(b.x, c.y, t[5], t[4]);
  exact::two_product(-b.y, c.x, t[7], t[6]);
  exact::two_product(c.x, a.y, t[9], t[8]);
  exact::two_product(-c.y, a.x, t[11], t[10]);
  double s1[4], s2[4], s3[4], s12[8];
  const int n1 = exact::sum(2, t, 2, t + 2, s1);
  const int n2 = exact::sum(2, t + 4, 2, t + 6, s2);
  const int n3 = exact::sum(2, t + 8, 2, t + 10, s3);
  const int n12 = exact::sum(n1, s1, n2, s2, s12);
  return exact::sum(n12, s12, n3, s3, out);
}

int orient_exact(Vec2 a, Vec2 b, Vec2 c) {
  g_orient_exact.fetch_add(1, std::memory_order_relaxed);
  double e[12];
  const int n = orient_expansion(a, b, c, e);
  return exact::sign(n, e);
}

/// |p|^2 - w as an expansion (5 terms at most).
int lift_expansion(Vec2 p, double w, double* out) {
  double xx[2], yy[2], s[4];
  exact::two_product(p.x, p.x, xx[1], xx[0]);
  exact::two_product(p.y, p.y, yy[1], yy[0]);
  const int n = exact::sum(2, xx, 2, yy, s);
  const double mw = -w;
  return exact::sum(n, s, 1, &mw, out);
}

/// The sign of det | x y |p|^2-w 1 | over rows p0, p1, p2, q (positive: q in
/// conflict), expanded along the lift column:
///   + l0 O(p1,p2,q) - l1 O(p0,p2,q) + l2 O(p0,p1,q) - lq O(p0,p1,p2).
int power_exact(Vec2 p0, double w0, Vec2 p1, double w1, Vec2 p2, double w2, Vec2 q, double wq) {
  g_power_exact.fetch_add(1, std::memory_order_relaxed);
  const Vec2 P[4] = {p0, p1, p2, q};
  const double W[4] = {w0, w1, w2, wq};
  static constexpr int kOthers[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};
  double total[512], acc[512];
  int n = 0;
  for (int i = 0; i < 4; ++i) {
    double l[5], o[12], term[120], scratch[240];
    const int nl = lift_expansion(P[i], W[i], l);
    const int no = orient_expansion(P[kOthers[i][0]], P[kOthers[i][1]], P[kOthers[i][2]], o);
    int nt = exact::product(nl, l, no, o, term, scratch);
    if (i % 2 == 1)
      for (int k = 0; k < nt; ++k) term[k] = -term[k];
    const int len = exact::sum(n, total, nt, term, acc);
    std::copy(acc, acc + len, total);
    n = len;
  }
  return exact::sign(n, total);
}

/// The sign of det | a lift 1 | over rows p0, p1, q for collinear points,
/// a being x (or y when p0.x == p1.x), times the sign of a1 - a0, as CGAL
/// computes it: positive when q conflicts.
int collinear_exact(Vec2 p0, double w0, Vec2 p1, double w1, Vec2 q, double wq) {
  g_power_exact.fetch_add(1, std::memory_order_relaxed);
  const bool use_x = p0.x != p1.x;
  const double a0 = use_x ? p0.x : p0.y, a1 = use_x ? p1.x : p1.y, aq = use_x ? q.x : q.y;
  const int cmp = a0 < a1 ? -1 : 1;  // CGAL: compare(p, q) for p = p0, q = p1
  // det = l0 (aq - a1) + l1 (a0 - aq) + lq (a1 - a0)
  double l0[5], l1[5], lq[5];
  const int n0 = lift_expansion(p0, w0, l0), n1 = lift_expansion(p1, w1, l1), nq = lift_expansion(q, wq, lq);
  double d0[2], d1[2], dq[2];
  exact::two_diff(aq, a1, d0[1], d0[0]);
  exact::two_diff(a0, aq, d1[1], d1[0]);
  exact::two_diff(a1, a0, dq[1], dq[0]);
  double t0[20], t1[20], tq[20], s[40], a[40], total[60];
  const int m0 = exact::product(n0, l0, 2, d0, t0, s);
  const int m1 = exact::product(n1, l1, 2, d1, t1, s);
  const int mq = exact::product(nq, lq, 2, dq, tq, s);
  const int k = exact::sum(m0, t0, m1, t1, a);
  const int n = exact::sum(k, a, mq, tq, total);
  // det | a lift 1 | with rows (p0, p1, q) equals the translated 2x2
  // (a0-aq)(l1-lq) - (l0-lq)(a1-aq) that CGAL signs; cmp orients it.
  return cmp * exact::sign(n, total);
}

}  // namespace

namespace predicates_detail {

int orientation_exact(Vec2 a, Vec2 b, Vec2 c) { return orient_exact(a, b, c); }

int power_test_exact(Vec2 p0, double w0, Vec2 p1, double w1, Vec2 p2, double w2, Vec2 q, double wq) {
  return -power_exact(p0, w0, p1, w1, p2, w2, q, wq);
}

int perturbed_tie(Vec2 p0, Vec2 p1, Vec2 p2, Vec2 q) {
  // Degenerate: the leading monomials of the perturbed determinant, from the
  // lexicographically largest point down (CGAL Regular_triangulation_2::power_test
  // with perturb; two steps suffice for a counter-clockwise p0 p1 p2).
  const Vec2* pts[4] = {&p0, &p1, &p2, &q};
  std::sort(pts, pts + 4, [](const Vec2* a, const Vec2* b) { return lex_less(*a, *b); });
  for (int i = 3; i > 1; --i) {
    if (pts[i] == &q) return 1;  // not in conflict
    int o = 0;
    if (pts[i] == &p2 && (o = orientation(p0, p1, q)) != 0) return -o;
    if (pts[i] == &p1 && (o = orientation(p0, q, p2)) != 0) return -o;
    if (pts[i] == &p0 && (o = orientation(q, p1, p2)) != 0) return -o;
  }
  return 1;  // unreachable for valid input (CGAL asserts); decide "no conflict"
}

}  // namespace predicates_detail

int power_test_collinear(Vec2 p0, double w0, Vec2 p1, double w1, Vec2 q, double wq) {
  const bool use_x = p0.x != p1.x;
  const double a0 = use_x ? p0.x - q.x : p0.y - q.y, a1 = use_x ? p1.x - q.x : p1.y - q.y;
  const double x0 = p0.x - q.x, y0 = p0.y - q.y, x1 = p1.x - q.x, y1 = p1.y - q.y;
  const double s0 = x0 * x0 + y0 * y0, s1 = x1 * x1 + y1 * y1;
  const double z0 = s0 - w0 + wq, z1 = s1 - w1 + wq;
  const double det = a0 * z1 - z0 * a1;
  const double perm = std::abs(a0) * (s1 + std::abs(w1) + std::abs(wq)) + std::abs(a1) * (s0 + std::abs(w0) + std::abs(wq));
  const double bound = kCollinearBound * perm;
  const int cmp = (use_x ? p0.x < p1.x : p0.y < p1.y) ? -1 : 1;
  if (perm > kTiny && std::isfinite(perm)) {
    if (det > bound) return -cmp;
    if (-det > bound) return cmp;
  }
  return -collinear_exact(p0, w0, p1, w1, q, wq);
}

double power_distance(Vec2 p, double w, Vec2 x) {
  const double dx = p.x - x.x, dy = p.y - x.y;
  return dx * dx + dy * dy - w;
}

PredicateCounters predicate_counters() {
  return {g_orient_exact.load(std::memory_order_relaxed), g_power_exact.load(std::memory_order_relaxed)};
}

// ---------------------------------------------------------------- CirclePolygon

namespace {
constexpr double kTwoPi = 6.283185307179586476925286766559;
double angle_from(double a0, Vec2 p) {
  double a = std::atan2(p.y, p.x) - a0;
  while (a < 0) a += kTwoPi;
  while (a >= kTwoPi) a -= kTwoPi;
  return a;
}
}  // namespace

void CirclePolygon::assign(std::span<const Vec2> ccw) {
  p_.assign(ccw.begin(), ccw.end());
  angle_.clear();
  origin_inside_ = false;
  inscribed_ = 0;
  const std::size_t m = p_.size();
  if (m < 3) return;
  a0_ = std::atan2(p_[0].y, p_[0].x);
  angle_.resize(m);
  for (std::size_t k = 0; k < m; ++k) angle_[k] = angle_from(a0_, p_[k]);
  origin_inside_ = true;
  for (std::size_t k = 0; k < m && origin_inside_; ++k)
    origin_inside_ = orientation(p_[k], p_[(k + 1) % m], Vec2{0, 0}) > 0;
  if (!origin_inside_) return;
  // Radius of the inscribed circle about the origin, shrunk well past the
  // rounding of its computation: inside it, a point is inside every edge.
  inscribed_ = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < m; ++k) {
    const Vec2 a = p_[k], b = p_[(k + 1) % m];
    inscribed_ = std::min(inscribed_, std::abs(a.x * b.y - a.y * b.x) / std::hypot(b.x - a.x, b.y - a.y));
  }
  inscribed_ *= 1 - 1e-9;
}

bool CirclePolygon::contains(Vec2 q) const {
  const std::size_t m = p_.size();
  if (m < 3) return false;
  if (!origin_inside_) {
    for (std::size_t e = 0; e < m; ++e)
      if (orientation(p_[e], p_[(e + 1) % m], q) <= 0) return false;
    return true;
  }
  if (std::hypot(q.x, q.y) < inscribed_) return true;
  // The edge whose angular sector (seen from the origin, inside the polygon)
  // holds q, and both neighbours (an angle rounded across a vertex).
  const double a = angle_from(a0_, q);
  const std::size_t g = std::size_t(std::upper_bound(angle_.begin(), angle_.end(), a) - angle_.begin() + m - 1) % m;
  for (std::size_t d : {m - 1, std::size_t(0), std::size_t(1)}) {
    const std::size_t e = (g + d) % m;
    if (orientation(p_[e], p_[(e + 1) % m], q) <= 0) return false;
  }
  return true;
}

}  // namespace rtm
