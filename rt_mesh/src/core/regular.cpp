// The runtime's regular-triangulation kernel, its public API (core/regular.h;
// docs/DESIGN.md "The runtime kernel"). The triangulation itself is
// regular_impl.h; seeding from stored faces and validation are
// regular_check.cpp; regular_fill and the one-shot regular_triangulation are
// regular_fill.cpp.
#include "regular_impl.h"

namespace rtm {

DynamicRegular::DynamicRegular(std::span<const float> uv_xy, std::span<const float> weights)
    : impl_(std::make_unique<Impl>()) {
  assert(uv_xy.size() == 2 * weights.size());
  Impl& d = *impl_;
  d.P.resize(weights.size());
  d.W.resize(weights.size());
  for (std::size_t i = 0; i < weights.size(); ++i)
    d.P[i] = {double(uv_xy[2 * i]), double(uv_xy[2 * i + 1])}, d.W[i] = double(weights[i]);
  d.init(std::uint32_t(weights.size()));
}

DynamicRegular::DynamicRegular(std::span<const Vec2> points, std::span<const double> weights)
    : impl_(std::make_unique<Impl>()) {
  assert(points.size() == weights.size());
  Impl& d = *impl_;
  d.P.assign(points.begin(), points.end());
  d.W.assign(weights.begin(), weights.end());
  d.init(std::uint32_t(points.size()));
}

DynamicRegular::~DynamicRegular() = default;
DynamicRegular::DynamicRegular(DynamicRegular&&) noexcept = default;
DynamicRegular& DynamicRegular::operator=(DynamicRegular&&) noexcept = default;

bool DynamicRegular::seeded() const { return impl_->seeded; }

void DynamicRegular::set_hints(std::span<const Tri> tris) {
  Impl& d = *impl_;
  const std::uint32_t n = d.n;
  d.adj_off.assign(n + 1, 0);
  for (const Tri& t : tris)
    if (t[0] < n && t[1] < n && t[2] < n)
      for (std::uint32_t v : t) ++d.adj_off[v + 1];
  for (std::uint32_t v = 0; v < n; ++v) d.adj_off[v + 1] += d.adj_off[v];
  d.adj.resize(d.adj_off[n]);
  std::vector<std::uint32_t> at(d.adj_off.begin(), d.adj_off.end() - 1);
  for (const Tri& t : tris)
    if (t[0] < n && t[1] < n && t[2] < n)
      for (int i = 0; i < 3; ++i) d.adj[at[t[std::size_t(i)]]++] = t[std::size_t(ccw(i))];
}

void DynamicRegular::build(std::span<const std::uint32_t> points) {
  Impl& d = *impl_;
  d.begin_rebuild();
  for (std::uint32_t h : d.hidden_list) d.hidden_at[h] = kNone;
  d.hidden_list.clear();
  std::fill(d.state.begin(), d.state.end(), std::uint8_t(0));
  d.clear_faces();
  d.batch.clear();
  for (std::uint32_t p : points)
    if (p < d.n && d.state[p] == 0) d.batch.push_back(p), d.state[p] = 6;  // listed (dedupe)
  for (std::uint32_t p : d.batch) d.state[p] = 0;
  d.asked = d.batch.size();
  std::vector<std::uint32_t> pts;
  pts.swap(d.batch);
  d.build_by_insertion(pts, /*hinted=*/true);
  d.batch.swap(pts);
}

std::size_t DynamicRegular::assign(std::span<const std::uint8_t> keep) {
  Impl& d = *impl_;
  assert(keep.size() == d.n);
  std::size_t target = 0, changes = 0;
  for (std::uint32_t i = 0; i < d.n; ++i) {
    const bool k = keep[i] != 0;
    target += k;
    changes += k != (d.state[i] != 0);
  }
  if (changes == 0) return 0;
  // Start afresh, by insertion in Hilbert order, when most of it changes.
  if (3 * changes > std::max(target, d.asked)) {
    d.begin_rebuild();
    for (std::uint32_t h : d.hidden_list) d.hidden_at[h] = kNone;
    d.hidden_list.clear();
    d.ensure_order();
    d.batch.clear();
    for (std::uint32_t i : d.order)
      if (keep[i]) d.batch.push_back(i);
    std::fill(d.state.begin(), d.state.end(), std::uint8_t(0));
    d.asked = target;
    d.clear_faces();
    std::vector<std::uint32_t> pts;
    pts.swap(d.batch);
    d.build_by_insertion(pts);
    d.batch.swap(pts);
    return changes;
  }
  thread_local std::vector<std::uint32_t> drops, adds;
  drops.clear(), adds.clear();
  for (std::uint32_t i = 0; i < d.n; ++i) {
    const bool k = keep[i] != 0, was = d.state[i] != 0;
    if (k != was) (k ? adds : drops).push_back(i);
  }
  return d.apply(drops, adds);
}

std::size_t DynamicRegular::apply(std::span<const std::uint32_t> removed, std::span<const std::uint32_t> added) {
  return impl_->apply(removed, added);
}

void DynamicRegular::insert(std::uint32_t point) {
  const std::uint32_t one[1] = {point};
  impl_->apply({}, one);
}

void DynamicRegular::remove(std::uint32_t point) {
  const std::uint32_t one[1] = {point};
  impl_->apply(one, {});
}

std::size_t DynamicRegular::points() const { return impl_->n; }
bool DynamicRegular::has_vertex(std::uint32_t point) const { return impl_->state[point] == 1; }
bool DynamicRegular::asked(std::uint32_t point) const { return impl_->state[point] != 0; }
std::size_t DynamicRegular::size() const { return impl_->asked; }
std::size_t DynamicRegular::hidden() const { return impl_->hidden_list.size(); }
std::size_t DynamicRegular::triangle_count() const { return impl_->finite; }

void DynamicRegular::triangles(std::span<const std::uint32_t> ids, std::vector<Tri>& out) const {
  const Impl& d = *impl_;
  out.clear();
  out.reserve(d.finite);
  for (std::size_t f = 0; f < d.V.size() / 3; ++f) {
    const std::uint32_t a = d.V[3 * f], b = d.V[3 * f + 1], c = d.V[3 * f + 2];
    if (a == kNone || a == d.n || b == d.n || c == d.n) continue;
    out.push_back({ids[a], ids[b], ids[c]});
  }
}

void DynamicRegular::neighbours(std::uint32_t point, std::vector<std::uint32_t>& out) const {
  const Impl& d = *impl_;
  out.clear();
  if (point >= d.n || d.state[point] != 1) return;
  const std::uint32_t f0 = d.vface[point];
  std::uint32_t f = f0;
  do {
    const int i = d.index_in(f, point);
    const std::uint32_t a = d.V[3 * f + ccw(i)];
    if (a != d.n) out.push_back(a);
    f = d.N[3 * f + ccw(i)];
  } while (f != f0);
}

bool DynamicRegular::adjacent(std::uint32_t a, std::uint32_t b) const {
  const Impl& d = *impl_;
  if (a >= d.n || b >= d.n || d.state[a] != 1 || d.state[b] != 1) return false;
  const std::uint32_t f0 = d.vface[a];
  std::uint32_t f = f0;
  do {
    const int i = d.index_in(f, a);
    if (d.V[3 * f + ccw(i)] == b) return true;
    f = d.N[3 * f + ccw(i)];
  } while (f != f0);
  return false;
}

std::uint32_t DynamicRegular::hull_next(std::uint32_t point) const {
  const Impl& d = *impl_;
  if (point >= d.n || d.state[point] != 1 || !d.two_d) return kNone;
  // Around the point: the infinite face (point, inf, next) -> next.
  const std::uint32_t f0 = d.vface[point];
  std::uint32_t f = f0;
  do {
    const int i = d.index_in(f, point);
    if (d.V[3 * f + ccw(i)] == d.n) return d.V[3 * f + cw(i)];
    f = d.N[3 * f + ccw(i)];
  } while (f != f0);
  return kNone;
}

void DynamicRegular::hull(std::vector<std::uint32_t>& out) const {
  const Impl& d = *impl_;
  out.clear();
  if (!d.two_d) return;
  // The infinite vertex's link is the hull, clockwise around it.
  const std::uint32_t f0 = d.vface[d.n];
  std::uint32_t f = f0;
  do {
    const int i = d.index_in(f, d.n);
    out.push_back(d.V[3 * f + cw(i)]);
    f = d.N[3 * f + ccw(i)];
  } while (f != f0 && out.size() <= d.n);
  // Around inf counter-clockwise is clockwise on the hull.
  std::reverse(out.begin(), out.end());
}

std::size_t DynamicRegular::hull_size() const {
  const Impl& d = *impl_;
  if (!d.two_d) return 0;
  return d.V.size() / 3 - d.free_faces.size() - d.finite;  // the infinite faces
}

std::size_t DynamicRegular::face_capacity() const { return impl_->V.size() / 3; }

Tri DynamicRegular::face(std::uint32_t f) const {
  const Impl& d = *impl_;
  const std::uint32_t a = d.V[3 * f], b = d.V[3 * f + 1], c = d.V[3 * f + 2];
  if (a == kNone || a == d.n || b == d.n || c == d.n) return {kNone, kNone, kNone};
  return {a, b, c};
}

bool DynamicRegular::hull_side(std::uint32_t f, int j) const {
  const Impl& d = *impl_;
  // The edge (V[j], V[j+1]) is opposite V[j+2].
  return d.inf_face(d.N[3 * f + ccw(ccw(j))]);
}

const DynamicRegular::Log& DynamicRegular::log() const { return impl_->log; }
void DynamicRegular::clear_log() {
  Impl& d = *impl_;
  d.log.rebuilt = false;
  d.log.created.clear(), d.log.destroyed.clear(), d.log.touched.clear(), d.log.hull.clear();
}
bool DynamicRegular::last_assign_incremental() const { return !impl_->log.rebuilt; }
const std::vector<std::uint32_t>& DynamicRegular::touched() const { return impl_->log.touched; }

}  // namespace rtm
