// Weights that turn a triangulation into a regular triangulation (paper §III.C):
// the scale-free rows, the verification, and the method selection.
#include "rt_mesh/core/weights.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "rows.h"
#include "rt_mesh/core/predicates.h"
#include "rt_mesh/core/regular.h"

namespace rtm {
namespace detail {

UnitFrame unit_frame(std::span<const Vec2> points) {
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  for (const Vec2& p : points) {
    x0 = std::min(x0, p.x), x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  }
  UnitFrame f;
  f.center = {0.5 * (x0 + x1), 0.5 * (y0 + y1)};
  f.scale = 0.5 * std::max(x1 - x0, y1 - y0);
  if (!(f.scale > 0)) f.scale = 1;
  return f;
}

std::vector<Vec2> to_unit(std::span<const Vec2> points, const UnitFrame& frame) {
  std::vector<Vec2> q(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) q[i] = frame.to_unit(points[i]);
  return q;
}

namespace {
double norm2(Vec2 a) { return a.x * a.x + a.y * a.y; }
double dist(Vec2 a, Vec2 b) { return std::hypot(a.x - b.x, a.y - b.y); }
}  // namespace

std::vector<Row> convexity_rows(std::span<const Vec2> q, const TriangulationInfo& info) {
  std::vector<Row> rows;
  rows.reserve(info.interior_edges.size() + info.collinear_boundary.size());
  for (const InteriorEdge& e : info.interior_edges) {
    // z_l above the plane of (i,j,k): A_s z_l + A_t z_i - A(i,l,k) z_j - A(i,j,l) z_k > 0,
    // with A_s = A(i,j,k), A_t = A(l,k,j) both > 0; divided by A_s A_t.
    const Vec2 pi = q[e.i], pj = q[e.j], pk = q[e.k], pl = q[e.l];
    const double As = area2(pi, pj, pk), At = area2(pl, pk, pj);
    const double inv = 1.0 / (As * At);
    Row r;
    r.v = {e.i, e.j, e.k, e.l};
    r.c = {At * inv, -area2(pi, pl, pk) * inv, -area2(pi, pj, pl) * inv, As * inv};
    rows.push_back(r);
  }
  for (const CollinearBoundaryVertex& b : info.collinear_boundary) {
    // z_v below the chord of its two hull-side neighbours.
    const Vec2 pa = q[b.prev], pv = q[b.v], pc = q[b.next];
    const double la = dist(pa, pv), lc = dist(pv, pc), t = la / (la + lc);
    const double inv = 1.0 / (la * lc);
    Row r;
    r.v = {b.prev, b.v, b.next, b.v};
    r.c = {(1 - t) * inv, -inv, t * inv, 0};
    rows.push_back(r);
  }
  for (Row& r : rows) {
    r.lifted_constant = 0;
    for (int m = 0; m < 4; ++m) r.lifted_constant += r.c[m] * norm2(q[r.v[m]]);
  }
  return rows;
}

}  // namespace detail

std::vector<double> edge_margins(const Triangulation2& t, const TriangulationInfo& info,
                                 std::span<const double> w) {
  const detail::UnitFrame frame = detail::unit_frame(t.points);
  const std::vector<Vec2> q = detail::to_unit(t.points, frame);
  std::vector<double> unit_w(w.size());
  const double s2 = frame.scale * frame.scale;
  for (std::size_t i = 0; i < w.size(); ++i) unit_w[i] = w[i] / s2;
  std::vector<double> out;
  for (const detail::Row& r : detail::convexity_rows(q, info)) out.push_back(r.value(unit_w));
  return out;
}

void subtract_affine_fit(std::span<const Vec2> points, std::span<double> weights) {
  // Normal equations of w ~ a + b x + c y, on centred coordinates.
  const std::size_t n = points.size();
  if (n < 3) return;
  double mx = 0, my = 0, mw = 0;
  for (std::size_t i = 0; i < n; ++i) mx += points[i].x, my += points[i].y, mw += weights[i];
  mx /= double(n), my /= double(n), mw /= double(n);
  double sxx = 0, sxy = 0, syy = 0, sxw = 0, syw = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = points[i].x - mx, y = points[i].y - my, w = weights[i] - mw;
    sxx += x * x, sxy += x * y, syy += y * y, sxw += x * w, syw += y * w;
  }
  const double det = sxx * syy - sxy * sxy;
  double b = 0, c = 0;
  if (std::abs(det) > 1e-300) {
    b = (sxw * syy - syw * sxy) / det;
    c = (syw * sxx - sxw * sxy) / det;
  }
  for (std::size_t i = 0; i < n; ++i)
    weights[i] -= mw + b * (points[i].x - mx) + c * (points[i].y - my);
}

namespace {

bool reproduces(const Triangulation2& t, const TriangulationInfo& info, std::span<const double> w) {
  for (double x : w)
    if (!std::isfinite(x)) return false;
  const RegularTriangulation rt = regular_triangulation(t.points, w);
  return rt.hidden == 0 && compare_triangles(info.triangles, rt.triangles).exact();
}

double min_of(const std::vector<double>& v) {
  double m = std::numeric_limits<double>::infinity();
  for (double x : v) m = std::min(m, x);
  return m;
}

}  // namespace

Result<WeightResult> regularize(const Triangulation2& t, const WeightOptions& options) {
  auto analyzed = analyze_triangulation(t);
  if (!analyzed) return analyzed.error();
  const TriangulationInfo& info = *analyzed;

  std::string lift_failure;
  if (options.method != WeightMethod::lp) {
    std::vector<double> stress = options.edge_stress;
    if (stress.empty()) stress.assign(info.interior_edges.size(), 1.0);
    if (stress.size() != info.interior_edges.size())
      return make_error("edge_stress: " + std::to_string(stress.size()) + " values for " +
                        std::to_string(info.interior_edges.size()) + " interior edges");
    auto lifted = lift_weights(t, info, stress);
    if (lifted && reproduces(t, info, *lifted)) {
      WeightResult r;
      r.regular = true;
      r.method = "lift";
      r.min_margin = min_of(edge_margins(t, info, *lifted));
      r.weights = std::move(lifted).value();
      return r;
    }
    lift_failure = lifted ? std::string("lifting weights did not reproduce the triangulation")
                          : lifted.error().message;
    if (options.method == WeightMethod::lift) return make_error(lift_failure + "; use the LP method");
  }

  // LP: the requested objective first, then the other one, then a larger
  // margin; weights are returned only once CGAL reproduces T from them.
  std::vector<WeightOptions> attempts{options};
  WeightOptions other = options;
  other.objective = options.objective == LpObjective::paper ? LpObjective::margin : LpObjective::paper;
  attempts.push_back(other);
  WeightOptions larger = options;
  larger.objective = LpObjective::paper;
  larger.eps = options.eps * 100;
  attempts.push_back(larger);
  std::string last_error;
  for (const WeightOptions& attempt : attempts) {
    auto solved = lp_weights(t, info, attempt);
    if (!solved) {  // numerical trouble in this attempt: try the next one
      last_error = solved.error().message;
      continue;
    }
    if (!solved->regular) return solved;  // infeasible: a verdict with failed edges
    if (reproduces(t, info, solved->weights)) {
      solved->min_margin = min_of(edge_margins(t, info, solved->weights));
      return solved;
    }
    last_error = "the LP reported feasible weights that did not reproduce the triangulation exactly";
  }
  return make_error(last_error + " (numerical trouble; the triangulation may be regular only with a tiny margin)");
}

}  // namespace rtm

namespace rtm {

std::vector<double> relative_margins(const Triangulation2& t, const TriangulationInfo& info,
                                     std::span<const double> w) {
  const detail::UnitFrame frame = detail::unit_frame(t.points);
  const double s2 = frame.scale * frame.scale;
  std::vector<double> out;
  out.reserve(info.interior_edges.size());
  for (const InteriorEdge& e : info.interior_edges) {
    const Vec2 pi = frame.to_unit(t.points[e.i]), pj = frame.to_unit(t.points[e.j]),
               pk = frame.to_unit(t.points[e.k]), pl = frame.to_unit(t.points[e.l]);
    auto z = [&](Vec2 q, std::uint32_t v) { return q.x * q.x + q.y * q.y - w[v] / s2; };
    const double terms[4] = {area2(pi, pj, pk) * z(pl, e.l), area2(pl, pk, pj) * z(pi, e.i),
                             -area2(pi, pl, pk) * z(pj, e.j), -area2(pi, pj, pl) * z(pk, e.k)};
    const double d = terms[0] + terms[1] + terms[2] + terms[3];
    const double mag = std::abs(terms[0]) + std::abs(terms[1]) + std::abs(terms[2]) + std::abs(terms[3]);
    out.push_back(mag > 0 ? d / mag : 0.0);
  }
  return out;
}

namespace {

/// The regular triangulation does not change when an affine function
/// a + b.x + c.y is added to all weights, but the float32 rounding error of a
/// weight grows with its magnitude. Where a crowded chart's margins are below
/// float resolution, rounding breaks edges in one small region; subtracting the
/// weights' least-squares plane over the vertices of the broken edges makes
/// the weights there tiny, and so their rounding error. Returns false when no
/// edge is broken (nothing to do) or the fit is degenerate.
bool gauge_to_broken_edges(const Triangulation2& t, const TriangulationInfo& info, const std::vector<float>& stored,
                           std::vector<double>& w) {
  std::vector<std::uint32_t> at;
  for (const InteriorEdge& e : info.interior_edges)
    if (power_test(t.points[e.i], stored[e.i], t.points[e.j], stored[e.j], t.points[e.k], stored[e.k], t.points[e.l],
                   stored[e.l]) <= 0)
      at.insert(at.end(), {e.i, e.j, e.k, e.l});
  if (at.size() < 3) return false;
  double cx = 0, cy = 0;
  for (std::uint32_t v : at) cx += t.points[v].x, cy += t.points[v].y;
  cx /= double(at.size()), cy /= double(at.size());
  // Normal equations of the plane fit, centred at the cluster.
  double m[3][4] = {};
  for (std::uint32_t v : at) {
    const double row[3] = {1.0, t.points[v].x - cx, t.points[v].y - cy};
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) m[r][c] += row[r] * row[c];
      m[r][3] += row[r] * w[v];
    }
  }
  for (int i = 0; i < 3; ++i) {
    int p = i;
    for (int k = i + 1; k < 3; ++k)
      if (std::abs(m[k][i]) > std::abs(m[p][i])) p = k;
    std::swap(m[i], m[p]);
    if (!(std::abs(m[i][i]) > 0)) return false;
    for (int k = 0; k < 3; ++k) {
      if (k == i) continue;
      const double f = m[k][i] / m[i][i];
      for (int j = i; j < 4; ++j) m[k][j] -= f * m[i][j];
    }
  }
  const double a = m[0][3] / m[0][0], b = m[1][3] / m[1][1], c = m[2][3] / m[2][2];
  for (std::size_t v = 0; v < w.size(); ++v) w[v] -= a + b * (t.points[v].x - cx) + c * (t.points[v].y - cy);
  return true;
}

}  // namespace

Result<Float32Weights> float32_weights(const Triangulation2& t, const WeightOptions& options) {
  Triangulation2 rounded{std::vector<Vec2>(t.points.size()), t.triangles};
  Float32Weights out;
  out.uv.resize(2 * t.points.size());
  for (std::size_t i = 0; i < t.points.size(); ++i) {
    out.uv[2 * i] = static_cast<float>(t.points[i].x);
    out.uv[2 * i + 1] = static_cast<float>(t.points[i].y);
    rounded.points[i] = {double(out.uv[2 * i]), double(out.uv[2 * i + 1])};
  }
  auto analyzed = analyze_triangulation(rounded);
  if (!analyzed) return make_error("after rounding uv to float32: " + analyzed.error().message);
  const TriangulationInfo& info = *analyzed;

  auto store_and_verify = [&](std::span<const double> w, const std::string& method) {
    out.method = method;
    out.weights.resize(w.size());
    std::vector<double> stored(w.size());
    for (std::size_t i = 0; i < w.size(); ++i) {
      out.weights[i] = static_cast<float>(w[i]);
      stored[i] = out.weights[i];
    }
    const RegularTriangulation rt = regular_triangulation(out.uv, out.weights);
    const TriangleComparison c = compare_triangles(info.triangles, rt.triangles);
    out.exact = c.exact() && rt.hidden == 0;
    out.mismatched_triangles = c.missing + c.extra;
    out.hidden_vertices = rt.hidden;
    out.min_margin_over_float_resolution = min_of(relative_margins(rounded, info, stored)) / 0x1p-24;
    return out.exact;
  };

  std::string why;
  if (options.method != WeightMethod::lp) {
    std::vector<double> stress = options.edge_stress;
    if (stress.empty()) stress.assign(info.interior_edges.size(), 1.0);
    if (stress.size() != info.interior_edges.size()) return make_error("edge_stress: wrong count");
    auto balanced = rebalance_stress(rounded, info, stress);
    if (balanced) {
      auto w = lift_weights(rounded, info, *balanced);
      if (w && store_and_verify(*w, "lift")) return out;
      // Rounding broke edges of a crowded region: move the affine gauge there
      // (a few times, for a second region) and round again.
      for (int round = 0; w && round < 3 && gauge_to_broken_edges(rounded, info, out.weights, *w); ++round)
        if (store_and_verify(*w, "lift")) return out;
      why = w ? "lifting weights did not verify after rounding" : w.error().message;
    } else {
      why = balanced.error().message;
    }
    if (options.method == WeightMethod::lift) return out;  // exact == false: caller decides
  }
  auto solved = lp_weights(rounded, info, options);
  if (!solved) return make_error(solved.error().message);
  if (!solved->regular) return make_error("the rounded triangulation is not regular");
  std::vector<double> w = solved->weights;
  subtract_affine_fit(rounded.points, w);
  store_and_verify(w, solved->method);
  return out;
}

}  // namespace rtm
