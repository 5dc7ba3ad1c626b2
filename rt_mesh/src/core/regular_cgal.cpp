// The one translation unit that instantiates CGAL's 2D triangulations: exact
// predicates and Regular_triangulation_2 (paper §III.A, §IV: "we rebuild the
// regular triangulation ... using the one provided by the CGAL library").
// Kept alone so the rest of rt_mesh compiles without CGAL's templates and the
// GPL-3+ boundary of CGAL's triangulation packages stays visible.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Regular_triangulation_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/spatial_sort.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <utility>

#include "rt_mesh/core/predicates.h"
#include "rt_mesh/core/regular.h"

namespace rtm {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Regular_triangulation_vertex_base_2<K>;
using Vbi = CGAL::Triangulation_vertex_base_with_info_2<std::uint32_t, K, Vb>;
using Fb = CGAL::Regular_triangulation_face_base_2<K>;
using Tds = CGAL::Triangulation_data_structure_2<Vbi, Fb>;
using RT = CGAL::Regular_triangulation_2<K, Tds>;
using WP = K::Weighted_point_2;

RegularTriangulation build(std::vector<std::pair<WP, std::uint32_t>>& input) {
  RT rt;
  rt.insert(input.begin(), input.end());  // spatially sorted range insertion
  RegularTriangulation out;
  out.hidden = rt.number_of_hidden_vertices();
  out.vertices = rt.number_of_vertices();
  if (rt.dimension() < 2) return out;
  out.triangles.reserve(rt.number_of_faces());
  for (auto f : rt.finite_face_handles()) {
    out.triangles.push_back({f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()});
  }
  return out;
}

}  // namespace

int orientation(Vec2 a, Vec2 b, Vec2 c) {
  return static_cast<int>(CGAL::orientation(K::Point_2(a.x, a.y), K::Point_2(b.x, b.y), K::Point_2(c.x, c.y)));
}

int power_test(Vec2 p0, double w0, Vec2 p1, double w1, Vec2 p2, double w2, Vec2 q, double wq) {
  const auto side = K().power_side_of_oriented_power_circle_2_object()(
      WP(K::Point_2(p0.x, p0.y), w0), WP(K::Point_2(p1.x, p1.y), w1), WP(K::Point_2(p2.x, p2.y), w2),
      WP(K::Point_2(q.x, q.y), wq));
  // CGAL: ON_POSITIVE_SIDE means q is in conflict (inside the power circle of
  // a counter-clockwise triple). We return +1 for "outside / regular".
  return -static_cast<int>(side);
}

double power_distance(Vec2 p, double w, Vec2 x) {
  const double dx = p.x - x.x, dy = p.y - x.y;
  return dx * dx + dy * dy - w;
}

RegularTriangulation regular_triangulation(std::span<const Vec2> points, std::span<const double> weights,
                                           std::span<const std::uint32_t> ids) {
  assert(points.size() == weights.size());
  assert(ids.empty() || ids.size() == points.size());
  std::vector<std::pair<WP, std::uint32_t>> input;
  input.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    input.emplace_back(WP(K::Point_2(points[i].x, points[i].y), weights[i]),
                       ids.empty() ? static_cast<std::uint32_t>(i) : ids[i]);
  }
  return build(input);
}

RegularTriangulation regular_triangulation(std::span<const float> uv_xy, std::span<const float> weights,
                                           std::span<const std::uint32_t> ids) {
  assert(uv_xy.size() == 2 * weights.size());
  assert(ids.empty() || ids.size() == weights.size());
  std::vector<std::pair<WP, std::uint32_t>> input;
  input.reserve(weights.size());
  for (std::size_t i = 0; i < weights.size(); ++i) {
    input.emplace_back(WP(K::Point_2(double(uv_xy[2 * i]), double(uv_xy[2 * i + 1])), double(weights[i])),
                       ids.empty() ? static_cast<std::uint32_t>(i) : ids[i]);
  }
  return build(input);
}

// ---------------------------------------------------------------- DynamicRegular

namespace {
// CGAL::spatial_sort traits over point indices (sorts ids, not copies).
struct IndexSortTraits {
  const std::vector<WP>* p;
  using Point_2 = std::uint32_t;
  struct Less_x_2 {
    const std::vector<WP>* p;
    bool operator()(std::uint32_t a, std::uint32_t b) const { return (*p)[a].x() < (*p)[b].x(); }
  };
  struct Less_y_2 {
    const std::vector<WP>* p;
    bool operator()(std::uint32_t a, std::uint32_t b) const { return (*p)[a].y() < (*p)[b].y(); }
  };
  Less_x_2 less_x_2_object() const { return {p}; }
  Less_y_2 less_y_2_object() const { return {p}; }
};
}  // namespace

struct DynamicRegular::Impl {
  std::vector<WP> points;
  std::vector<RT::Vertex_handle> handle;  // per point; null when not inserted
  std::vector<std::uint8_t> in;           // per point: asked for (inserted, maybe hidden)
  std::size_t count = 0;
  RT rt;
  std::vector<std::uint32_t> batch, drops;  // scratch: points to insert, to remove
  std::vector<std::uint32_t> touched;  // see DynamicRegular::touched()
  bool incremental = false;            // the last assign() did not build afresh

  void clear() {
    rt.clear();
    std::fill(handle.begin(), handle.end(), RT::Vertex_handle());
    std::fill(in.begin(), in.end(), 0);
    count = 0;
  }
  /// Fresh range insertion of `keep`.
  void build(std::span<const std::uint8_t> keep) {
    clear();
    std::vector<std::pair<WP, std::uint32_t>> input;
    for (std::uint32_t i = 0; i < points.size(); ++i)
      if (keep[i]) input.emplace_back(points[i], i), in[i] = 1, ++count;
    rt.insert(input.begin(), input.end());
    for (auto v : rt.finite_vertex_handles()) handle[v->info()] = v;
  }
  void add(std::uint32_t i, RT::Face_handle hint) {
    in[i] = 1, ++count;
    const RT::Vertex_handle v = rt.insert(points[i], hint);
    if (v != RT::Vertex_handle() && !v->is_hidden()) {
      v->info() = i;
      handle[i] = v;
    }
  }
  void drop(std::uint32_t i) {
    in[i] = 0, --count;
    if (handle[i] == RT::Vertex_handle()) return;
    if (rt.dimension() == 2) {
      auto c = rt.incident_vertices(handle[i]), done = c;
      if (c != nullptr) do {
          if (!rt.is_infinite(c)) touched.push_back(c->info());
        } while (++c != done);
    }
    rt.remove(handle[i]);
    handle[i] = RT::Vertex_handle();
  }
};

DynamicRegular::DynamicRegular(std::span<const float> uv_xy, std::span<const float> weights)
    : impl_(std::make_unique<Impl>()) {
  assert(uv_xy.size() == 2 * weights.size());
  impl_->points.reserve(weights.size());
  for (std::size_t i = 0; i < weights.size(); ++i)
    impl_->points.emplace_back(K::Point_2(double(uv_xy[2 * i]), double(uv_xy[2 * i + 1])), double(weights[i]));
  impl_->handle.assign(weights.size(), RT::Vertex_handle());
  impl_->in.assign(weights.size(), 0);
}
DynamicRegular::~DynamicRegular() = default;
DynamicRegular::DynamicRegular(DynamicRegular&&) noexcept = default;
DynamicRegular& DynamicRegular::operator=(DynamicRegular&&) noexcept = default;

std::size_t DynamicRegular::assign(std::span<const std::uint8_t> keep) {
  Impl& d = *impl_;
  assert(keep.size() == d.points.size());
  // One pass: what goes, what comes, how many stay.
  d.drops.clear();
  d.batch.clear();
  std::size_t target = 0;
  for (std::uint32_t i = 0; i < keep.size(); ++i) {
    const bool k = keep[i] != 0, was = d.in[i] != 0;
    target += k;
    if (k != was) (k ? d.batch : d.drops).push_back(i);
  }
  const std::size_t changes = d.drops.size() + d.batch.size();
  d.touched.clear();
  d.incremental = true;
  if (changes == 0) return 0;
  // Most of it changes: a fresh spatially sorted insertion is faster. Also
  // while points are hidden (their handles are not tracked; never the case
  // for a baked chart's subsets).
  if (4 * changes > std::max(target, d.count) || d.rt.dimension() < 2 || d.rt.number_of_hidden_vertices() > 0) {
    d.incremental = false;
    d.build(keep);
    return changes;
  }
  // Removals first (the triangulation only shrinks), then insertions in
  // spatial order, each located from the previous one.
  for (std::uint32_t i : d.drops) d.drop(i);
  if (!d.batch.empty()) {
    CGAL::spatial_sort(d.batch.begin(), d.batch.end(), IndexSortTraits{&d.points});
    RT::Face_handle hint;
    for (std::uint32_t i : d.batch) {
      d.touched.push_back(i);
      d.add(i, hint);
      if (d.handle[i] != RT::Vertex_handle()) hint = d.handle[i]->face();
    }
  }
  if (d.rt.number_of_hidden_vertices() > 0) d.build(keep), d.incremental = false;  // hidden handles: start over
  return changes;
}

void DynamicRegular::insert(std::uint32_t point) {
  Impl& d = *impl_;
  if (d.in[point]) return;
  d.add(point, RT::Face_handle());
  if (d.rt.dimension() < 2 || d.rt.number_of_hidden_vertices() > 0) {
    const std::vector<std::uint8_t> keep(d.in.begin(), d.in.end());
    d.build(keep);
  }
}

bool DynamicRegular::has_vertex(std::uint32_t point) const { return impl_->handle[point] != RT::Vertex_handle(); }
std::size_t DynamicRegular::size() const { return impl_->count; }
std::size_t DynamicRegular::hidden() const { return impl_->rt.number_of_hidden_vertices(); }

void DynamicRegular::triangles(std::span<const std::uint32_t> ids, std::vector<Tri>& out) const {
  out.clear();
  const RT& rt = impl_->rt;
  if (rt.dimension() < 2) return;
  out.reserve(rt.number_of_faces());
  for (auto f : rt.finite_face_handles())
    out.push_back({ids[f->vertex(0)->info()], ids[f->vertex(1)->info()], ids[f->vertex(2)->info()]});
}

bool DynamicRegular::last_assign_incremental() const { return impl_->incremental; }
const std::vector<std::uint32_t>& DynamicRegular::touched() const { return impl_->touched; }

bool DynamicRegular::adjacent(std::uint32_t a, std::uint32_t b) const {
  const Impl& d = *impl_;
  if (d.handle[a] == RT::Vertex_handle() || d.handle[b] == RT::Vertex_handle() || d.rt.dimension() < 1) return false;
  return d.rt.tds().is_edge(d.handle[a], d.handle[b]);
}

void DynamicRegular::neighbours(std::uint32_t point, std::vector<std::uint32_t>& out) const {
  out.clear();
  const RT& rt = impl_->rt;
  const RT::Vertex_handle v = impl_->handle[point];
  if (v == RT::Vertex_handle() || rt.dimension() < 1) return;
  auto c = rt.incident_vertices(v), done = c;
  if (c == nullptr) return;
  do {
    if (!rt.is_infinite(c)) out.push_back(c->info());
  } while (++c != done);
}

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
