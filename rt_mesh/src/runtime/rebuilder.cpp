// Per-chart rebuild of the LOD kept set, ChartRebuilder (runtime/rebuilder.h); the
// whole primitive (LOD, morph, fallback) is primitive_rebuilder.cpp.
#include "rt_mesh/runtime/rebuilder.h"

#include <algorithm>
#include <unordered_map>

#include "diagonal_guard.h"
#include "rt_mesh/runtime/executor.h"
#include "rt_mesh/runtime/indices.h"
#include "rt_mesh/core/predicates.h"

namespace rtm {

RegularTriangulation rebuild_chart(const BakedChart& chart, std::span<const std::uint8_t> keep) {
  if (keep.empty()) return regular_triangulation(chart.uv, chart.weights, chart.vertices);
  std::vector<float> uv, w;
  std::vector<std::uint32_t> ids;
  for (std::size_t i = 0; i < chart.vertices.size(); ++i) {
    if (!keep[i]) continue;
    uv.push_back(chart.uv[2 * i]), uv.push_back(chart.uv[2 * i + 1]);
    w.push_back(chart.weights[i]);
    ids.push_back(chart.vertices[i]);
  }
  return regular_triangulation(uv, w, ids);
}

// ---------------------------------------------------------------- ChartRebuilder

namespace {
constexpr std::uint32_t kNone = UINT32_MAX;
}  // namespace

struct ChartRebuilder::Chart {
  explicit Chart(const BakedChart& c) : rt(c.uv, c.weights) {}
  DynamicRegular rt;
  std::vector<std::uint8_t> on_boundary;  // per local point
  std::vector<std::uint8_t> want;         // per local point: kept as asked
  std::uint32_t want_boundary = 0;        // kept boundary points
  std::size_t want_count = 0;             // kept points
  std::vector<std::uint32_t> guard;       // guard vertices in rt (interior, not wanted)
  std::size_t guard_unresolved = 0;       // linked diagonals the last repair could not split
  std::vector<std::uint32_t> peeled;      // wanted interior points left out (outside the kept boundary)
  std::vector<std::uint32_t> rem, add;    // this update's changes (local)
  bool boundary_came = false;
  std::vector<std::uint32_t> fpos;        // kernel face -> pool position (kNone: not placed)
  std::vector<std::uint8_t> fchord;       // kernel face -> its edges counted across charts (bits, as placed)
  std::size_t placed = 0;                 // faces in the pool
  std::vector<std::uint32_t> freed;       // pool positions its gone faces left in this update (its own to reuse)
  std::vector<std::uint8_t> own;          // per local point: its vertex_chart is this chart (provoking vertex)
  std::vector<Tri> seed_tris;             // the stored faces in local ids (seed() verifies them; then the hints)
  bool hinted = false;                    // the kernel has its full-detail neighbours as insertion hints
  std::vector<std::uint32_t> order;       // local points, coarse to fine (the LOD keys), for fresh builds
  std::string seed_problem, problem;
  std::size_t changes = 0;
  bool dirty = false;
  bool built = false;  // the kernel holds this chart's triangulation (built at its first update)
};

ChartRebuilder::ChartRebuilder(const BakedMesh& baked, std::span<const Tri> mesh_triangles,
                               std::span<const std::uint32_t> weld, std::span<const std::uint32_t> vertex_chart,
                               IndexPool* pool, std::span<const std::uint32_t> insertion_order)
    : baked_(baked),
      vertex_chart_(vertex_chart.begin(), vertex_chart.end()),
      pool_(pool ? pool : &own_pool_) {
  const std::size_t K = baked.charts.size();
  std::size_t n = 0;
  for (const BakedChart& c : baked.charts)
    for (std::uint32_t v : c.vertices) n = std::max<std::size_t>(n, std::size_t(v) + 1);
  n = std::max(n, weld.size());
  // Where each mesh vertex lives: (chart, local) pairs, CSR.
  where_off_.assign(n + 1, 0);
  for (const BakedChart& c : baked.charts)
    for (std::uint32_t v : c.vertices) ++where_off_[v + 1];
  for (std::size_t v = 0; v < n; ++v) where_off_[v + 1] += where_off_[v];
  where_pair_.resize(where_off_[n]);
  {
    std::vector<std::uint32_t> at(where_off_.begin(), where_off_.end() - 1);
    for (std::uint32_t c = 0; c < K; ++c)
      for (std::uint32_t i = 0; i < baked.charts[c].vertices.size(); ++i)
        where_pair_[at[baked.charts[c].vertices[i]]++] = (std::uint64_t(c) << 32) | i;
  }
  want_.assign(n, 1);  // the seed: full detail
  on_rim_.assign(n, 0);
  // Each chart's faces in its local ids (or, without faces, its own regular
  // triangulation: the chart's point indices).
  const bool from_mesh = !mesh_triangles.empty() && mesh_triangles.size() == baked.face_chart.size();
  std::vector<std::vector<Tri>> local;
  if (from_mesh) {
    local = chart_local_triangles(baked, mesh_triangles, weld);
  } else {
    local.resize(K);
    for (std::uint32_t c = 0; c < K; ++c)
      local[c] = regular_triangulation(std::span<const float>(baked.charts[c].uv),
                                       std::span<const float>(baked.charts[c].weights))
                     .triangles;
  }
  guard_ = std::make_unique<DiagonalGuard>(baked, local, weld);
  charts_.reserve(K);
  for (std::uint32_t c = 0; c < K; ++c) {
    const BakedChart& bc = baked.charts[c];
    charts_.emplace_back(bc);
    Chart& ch = charts_.back();
    const std::size_t m = bc.vertices.size();
    ch.on_boundary.assign(m, 0);
    for (std::uint32_t b : bc.boundary)
      if (b < m) ch.on_boundary[b] = 1, on_rim_[bc.vertices[b]] = 1;
    ch.want.assign(m, 1);
    ch.want_count = m;
    ch.want_boundary = std::uint32_t(bc.boundary.size());
    ch.own.assign(m, 0);
    for (std::uint32_t i = 0; i < m; ++i)
      ch.own[i] = bc.vertices[i] < vertex_chart_.size() && vertex_chart_[bc.vertices[i]] == c;
  }
  // The ids edge ends are counted under (chord_id_): welded positions,
  // except where the stored faces hold a directed edge between rim positions
  // more than once (not manifold there).
  {
    auto W = [&](std::uint32_t v) { return v < weld.size() ? weld[v] : v; };
    chord_id_.resize(n);
    for (std::uint32_t v = 0; v < n; ++v) chord_id_[v] = W(v);
    if (from_mesh) {
      std::vector<std::uint64_t> rim_edges;  // sorted: a directed edge twice sits next to itself
      for (const Tri& t : mesh_triangles)
        for (int k = 0; k < 3; ++k) {
          const std::uint32_t a = t[std::size_t(k)], b = t[std::size_t((k + 1) % 3)];
          if (a < n && b < n && on_rim_[a] && on_rim_[b]) rim_edges.push_back((std::uint64_t(W(a)) << 32) | W(b));
        }
      std::sort(rim_edges.begin(), rim_edges.end());
      std::vector<std::uint8_t> apart;  // per welded position
      for (std::size_t k = 1; k < rim_edges.size(); ++k)
        if (rim_edges[k] == rim_edges[k - 1]) {
          if (apart.empty()) apart.assign(n, 0);
          apart[rim_edges[k] >> 32] = apart[rim_edges[k] & 0xffffffffu] = 1;
        }
      if (!apart.empty())
        for (std::uint32_t v = 0; v < n; ++v)
          if (W(v) < n && apart[W(v)]) chord_id_[v] = v;
    }
  }
  // The coarse-to-fine order of fresh builds, per chart.
  if (!insertion_order.empty())
    for (std::uint32_t v : insertion_order)
      if (v < n)
        for (std::uint32_t k = where_off_[v]; k < where_off_[v + 1]; ++k)
          charts_[where_pair_[k] >> 32].order.push_back(std::uint32_t(where_pair_[k]));
  // Each chart is built at its first update: seeded from its faces (verified)
  // when most of it is asked for, else by insertion (the faces only hint).
  for (std::uint32_t c = 0; c < K; ++c) charts_[c].seed_tris = std::move(local[c]);
  pool_->reset(index_capacity(baked));
  owner_.clear();
  owner_.reserve(pool_->capacity());
  last_rebuilt_ = 0;
}

/// Builds chart c's kernel for the first time: from the seed (the stored
/// faces, verified: they must be the regular triangulation of the stored
/// values, and close on the stored boundary loop) when three quarters of it or
/// more are asked for, then the rest removed; else by insertion of what is
/// asked, coarse to fine.
void ChartRebuilder::build_chart(Chart& ch, std::size_t c) {
  const BakedChart& bc = baked_.charts[c];
  const std::size_t m = bc.vertices.size();
  std::size_t wanted = 0;
  for (std::uint8_t w : ch.want) wanted += w;
  ch.built = true;
  if (4 * wanted >= 3 * m || ch.order.size() != m) {
    if (Status s = ch.rt.seed(ch.seed_tris); !s) {
      ch.seed_problem = "its stored faces are not the regular triangulation of its stored values: " + s.error().message;
    } else {
      thread_local std::vector<std::uint32_t> hull;
      ch.rt.hull(hull);
      const std::size_t nb = bc.boundary.size();
      const std::size_t at = nb ? std::size_t(std::find(hull.begin(), hull.end(), bc.boundary[0]) - hull.begin()) : 0;
      bool same = nb >= 3 && hull.size() == nb && at < nb;
      for (std::size_t k = 0; same && k < nb; ++k) same = hull[(at + k) % nb] == bc.boundary[k];
      if (!same)
        ch.seed_problem = "its stored boundary loop (" + std::to_string(nb) +
                          " vertices) is not the boundary of its faces (" + std::to_string(hull.size()) + ")";
    }
    if (!ch.seed_problem.empty()) {
      ch.problem = ch.seed_problem;
      std::vector<std::uint8_t> all(m, 1);
      ch.rt.assign(all);  // something to draw from; the primitive falls back anyway
      ch.rem.clear(), ch.add.clear();
      return;
    }
    ch.rem.clear(), ch.add.clear();
    for (std::uint32_t i = 0; i < m; ++i)
      if (!ch.want[i]) ch.rem.push_back(i);
    return;  // update_chart removes ch.rem
  }
  // Not seeded: the stored faces are still checked against the stored uv
  // (every one counter-clockwise there, O(F) orientations), so chart vertices
  // shuffled or offsets shifted after the bake are caught at once; weights
  // altered so that full detail changes are caught by the seed only (the
  // rebuilds' hull and overlap checks keep the surface closed either way).
  for (std::size_t f = 0; f < ch.seed_tris.size(); ++f) {
    const Tri& t = ch.seed_tris[f];
    auto at = [&](std::uint32_t i) { return Vec2{double(bc.uv[2 * i]), double(bc.uv[2 * i + 1])}; };
    if (t[0] >= m || t[1] >= m || t[2] >= m || orientation(at(t[0]), at(t[1]), at(t[2])) <= 0) {
      ch.seed_problem = "its stored faces do not match its stored uv (face " + std::to_string(f) +
                        (t[0] >= m || t[1] >= m || t[2] >= m ? " uses a vertex it does not hold)" : " is not counter-clockwise there)");
      ch.problem = ch.seed_problem;
      std::vector<std::uint8_t> all(m, 1);
      ch.rt.assign(all);
      ch.rem.clear(), ch.add.clear();
      return;
    }
  }
  // Coarse to fine (a Z-order sort of rounds, BRIO, measured no faster:
  // the keys' own order is already spread evenly).
  thread_local std::vector<std::uint32_t> pts;
  pts.clear();
  for (std::uint32_t i : ch.order)
    if (ch.want[i]) pts.push_back(i);
  give_hints(ch);
  ch.rt.build(pts);
  ch.rem.clear(), ch.add.clear();
}

ChartRebuilder::~ChartRebuilder() = default;

const std::string& ChartRebuilder::chart_problem(std::size_t chart) const { return charts_[chart].problem; }
const DynamicRegular& ChartRebuilder::kernel(std::size_t chart) const { return charts_[chart].rt; }

void ChartRebuilder::count_chords(const Tri& t, unsigned mask, int delta, std::size_t c) {
  for (int k = 0; k < 3; ++k) {
    if (!(mask & (1u << k))) continue;
    const std::uint32_t a = t[std::size_t(k)], b = t[std::size_t((k + 1) % 3)];
    const std::uint64_t e = (std::uint64_t(chord_id_[a]) << 32) | chord_id_[b];
    if (delta < 0) {
      chord_count_.sub(e);
    } else if (chord_count_.add(e) > 1 && overlap_.empty()) {
      overlap_ = "chart " + std::to_string(c) + " builds edge (" + std::to_string(e >> 32) + "," +
                 std::to_string(e & 0xffffffffu) + ") that another chart builds too (charts overlap)";
    }
  }
}

namespace {
constexpr std::uint64_t kEmptyKey = ~std::uint64_t(0);
std::size_t home(std::uint64_t k, std::size_t mask) { return std::size_t((k * 0x9E3779B97F4A7C15ull) >> 20) & mask; }
}  // namespace

std::uint32_t ChartRebuilder::EdgeCounts::add(std::uint64_t k) {
  if (2 * (size + 1) > key.size()) {  // grow to keep the load under a half
    std::vector<std::uint64_t> old_key = std::move(key);
    std::vector<std::uint32_t> old_count = std::move(count);
    const std::size_t cap = std::max<std::size_t>(64, 2 * old_key.size());
    key.assign(cap, kEmptyKey), count.assign(cap, 0);
    size = 0;
    for (std::size_t i = 0; i < old_key.size(); ++i)
      if (old_key[i] != kEmptyKey) {
        std::size_t j = home(old_key[i], cap - 1);
        while (key[j] != kEmptyKey) j = (j + 1) & (cap - 1);
        key[j] = old_key[i], count[j] = old_count[i], ++size;
      }
  }
  const std::size_t mask = key.size() - 1;
  std::size_t j = home(k, mask);
  while (key[j] != kEmptyKey && key[j] != k) j = (j + 1) & mask;
  if (key[j] == kEmptyKey) key[j] = k, count[j] = 0, ++size;
  return ++count[j];
}

void ChartRebuilder::EdgeCounts::sub(std::uint64_t k) {
  if (key.empty()) return;
  const std::size_t mask = key.size() - 1;
  std::size_t i = home(k, mask);
  while (key[i] != kEmptyKey && key[i] != k) i = (i + 1) & mask;
  if (key[i] == kEmptyKey || --count[i] > 0) return;
  // Backward-shift deletion: later entries of the probe run move up.
  key[i] = kEmptyKey, --size;
  for (std::size_t j = (i + 1) & mask; key[j] != kEmptyKey; j = (j + 1) & mask) {
    const std::size_t h = home(key[j], mask);
    const bool movable = i <= j ? (h <= i || h > j) : (h <= i && h > j);
    if (movable) key[i] = key[j], count[i] = count[j], key[j] = kEmptyKey, i = j;
  }
}

void ChartRebuilder::place(std::size_t c, std::uint32_t face, std::vector<std::uint32_t>* free_positions) {
  Chart& ch = charts_[c];
  if (face >= ch.fpos.size()) ch.fpos.resize(ch.rt.face_capacity(), kNone), ch.fchord.resize(ch.rt.face_capacity(), 0);
  if (ch.fpos[face] != kNone) return;
  Tri l = ch.rt.face(face);
  if (l[0] == DynamicRegular::kNone) return;  // dead again, or infinite
  // The provoking vertex (flat chart colour): one of this chart's own.
  for (int i = 0; i < 3; ++i)
    if (ch.own[l[std::size_t(i)]]) {
      std::rotate(l.begin(), l.begin() + i, l.end());
      break;
    }
  unsigned mask = 0;  // the edges between two chart-boundary vertices: counted across charts
  for (int k = 0; k < 3; ++k)
    if (ch.on_boundary[l[std::size_t(k)]] && ch.on_boundary[l[std::size_t((k + 1) % 3)]]) mask |= 1u << k;
  const auto& ids = baked_.charts[c].vertices;
  const Tri t{ids[l[0]], ids[l[1]], ids[l[2]]};
  if (mask) count_chords(t, mask, +1, c);
  std::uint32_t pos;
  if (free_positions && !free_positions->empty()) {  // a place a gone face left
    pos = free_positions->back();
    free_positions->pop_back();
    pool_->set(pos, t);
  } else {
    pos = pool_->add(t);
  }
  if (owner_.size() <= pos) owner_.resize(std::size_t(pos) + 1);
  owner_[pos] = (std::uint64_t(c) << 32) | face;
  ch.fpos[face] = pos;
  ch.fchord[face] = std::uint8_t(mask);
  ++ch.placed;
}

/// The whole index list again from the kernels' faces, chart by chart.
/// O(faces + face capacities).
void ChartRebuilder::repack() {
  pool_->reset(pool_->capacity());
  owner_.clear();
  chord_count_.clear();
  for (std::size_t c = 0; c < charts_.size(); ++c) {
    Chart& ch = charts_[c];
    ch.fpos.assign(ch.rt.face_capacity(), kNone), ch.fchord.assign(ch.rt.face_capacity(), 0);
    ch.placed = 0;
    for (std::uint32_t f = 0; f < ch.rt.face_capacity(); ++f) place(c, f);
  }
}

/// The pool's holes (positions no face holds any more) closed by moving the
/// last triangles into them, smallest hole first.
void ChartRebuilder::close_holes() {
  if (holes_.empty()) return;
  std::sort(holes_.begin(), holes_.end());
  std::size_t i = 0, j = holes_.size();
  while (i < j) {
    const std::uint32_t last = std::uint32_t(pool_->size() - 1);
    if (holes_[j - 1] == last) {  // the end is a hole itself: drop it
      pool_->remove(last);
      --j;
      continue;
    }
    const std::uint32_t hole = holes_[i++];
    pool_->remove(hole);  // the last triangle moves into the hole
    const std::uint64_t o = owner_[last];
    owner_[hole] = o;
    charts_[o >> 32].fpos[o & 0xffffffffu] = hole;
  }
  holes_.clear();
}

/// The stored faces become the kernel's insertion hints (once; a chart shown
/// at full detail never needs them), then are released.
void ChartRebuilder::give_hints(Chart& ch) {
  if (ch.hinted) return;
  ch.rt.set_hints(ch.seed_tris);
  ch.hinted = true;
  std::vector<Tri>().swap(ch.seed_tris);
}

void ChartRebuilder::update_chart(Chart& ch, std::size_t c) {
  DynamicRegular& rt = ch.rt;
  const BakedChart& bc = baked_.charts[c];
  ch.changes = 0;
  if (!ch.built) build_chart(ch, c);
  if (!ch.seed_problem.empty()) return;  // falls back; nothing to rebuild
  if (!ch.add.empty() || !ch.rem.empty()) give_hints(ch);  // a seeded chart changing for the first time
  // Most of the chart goes (more points leave than half of those that
  // stay): what stays is built afresh, coarse to fine, which costs less than
  // the removals (on the 933k-vertex asset a step to a coarse bucket took
  // 15-80 ms this way instead of 105-280 ms). Guard and peeled points are
  // found again by the steps below.
  if (ch.order.size() == bc.vertices.size() && ch.want_count < 2 * ch.rem.size()) {
    ch.guard.clear(), ch.peeled.clear();
    thread_local std::vector<std::uint32_t> pts;
    pts.clear();
    for (std::uint32_t i : ch.order)
      if (ch.want[i]) pts.push_back(i);
    rt.build(pts);
    ch.changes += ch.rem.size() + ch.add.size();
  } else {
    // Guard vertices no longer asked for go (the guard finds what is needed
    // again); peeled points no longer wanted are forgotten.
    for (std::uint32_t g : ch.guard)
      if (!ch.want[g]) ch.rem.push_back(g);
    ch.guard.clear();
    std::erase_if(ch.peeled, [&](std::uint32_t p) { return !ch.want[p]; });
    ch.changes += rt.apply(ch.rem, ch.add);
  }
  // Peeled points inside the kept boundary again (a boundary point came back).
  if (ch.boundary_came && !ch.peeled.empty()) {
    thread_local std::vector<Vec2> poly;
    poly.clear();
    for (std::uint32_t b : bc.boundary)
      if (ch.want[b]) poly.push_back({double(bc.uv[2 * b]), double(bc.uv[2 * b + 1])});
    const CirclePolygon inside(poly);
    thread_local std::vector<std::uint32_t> back;
    back.clear();
    std::erase_if(ch.peeled, [&](std::uint32_t p) {
      if (!inside.contains({double(bc.uv[2 * p]), double(bc.uv[2 * p + 1])})) return false;
      back.push_back(p);
      return true;
    });
    ch.changes += rt.apply({}, back);
  }
  // Peel: a wanted interior point on the hull lies outside the polygon of the
  // kept boundary points; it leaves until that boundary returns. Only points
  // the changes touched can have become hull vertices.
  thread_local std::vector<std::uint32_t> peel, hull;
  for (int round = 0; round < 1 << 20; ++round) {
    peel.clear();
    if (rt.log().rebuilt) {
      rt.hull(hull);
      for (std::uint32_t v : hull)
        if (!ch.on_boundary[v]) peel.push_back(v);
    } else {
      // Only the ends of new hull edges can have joined the hull.
      for (std::uint32_t v : rt.log().hull)
        if (!ch.on_boundary[v] && rt.has_vertex(v) && rt.hull_next(v) != DynamicRegular::kNone) peel.push_back(v);
    }
    std::sort(peel.begin(), peel.end());
    peel.erase(std::unique(peel.begin(), peel.end()), peel.end());
    if (peel.empty()) break;
    for (std::uint32_t v : peel)
      if (ch.want[v]) ch.peeled.push_back(v);
    ch.changes += rt.apply(peel, {});
  }
  // The linked-diagonal guard.
  // Diagonals it left unresolved last time are old edges now, not in the
  // log: check every face until none is left (as a fresh build would).
  const std::size_t before = ch.guard.size();
  const bool check_all = ch.guard_unresolved > 0;
  ch.guard_unresolved = 0;
  guard_->repair(std::uint32_t(c), rt, ch.guard, &ch.guard_unresolved, check_all);
  ch.changes += ch.guard.size() - before;
  // Untrusted data: the hull must be exactly the kept boundary points (all
  // hull vertices are boundary points after the peel; unwanted boundary
  // points are not in rt), so counting them is enough.
  ch.problem.clear();
  if (ch.want_boundary >= 3 && rt.hull_size() != ch.want_boundary) {
    std::uint32_t missing = kNone;
    for (std::uint32_t b : bc.boundary)
      if (ch.want[b] && rt.hull_next(b) == DynamicRegular::kNone) {
        missing = b;
        break;
      }
    ch.problem = missing != kNone ? "kept boundary vertex " + std::to_string(bc.vertices[missing]) + " is " +
                                        (rt.has_vertex(missing) ? "inside its chart's hull" : "hidden by the weights")
                                  : std::to_string(rt.hull_size()) + " hull vertices for " +
                                        std::to_string(ch.want_boundary) + " kept boundary vertices";
  }
}

void ChartRebuilder::update(std::span<const std::uint8_t> kept, Executor* executor) {
  came_.clear(), went_.clear();
  const std::size_t n = want_.size();
  for (std::size_t v = 0; v < n; ++v) {
    const std::uint8_t k = v < kept.size() && kept[v] ? 1 : 0;
    if (k != want_[v]) (k ? came_ : went_).push_back(std::uint32_t(v));
  }
  const std::vector<std::uint32_t> came = came_, went = went_;
  update_changes(came, went, executor);
}

void ChartRebuilder::update_changes(std::span<const std::uint32_t> came, std::span<const std::uint32_t> went,
                                    Executor* executor) {
  // Distribute the changes to the charts that hold the vertices.
  todo_.clear();
  auto touch = [&](std::uint32_t v, bool on) {
    if (v >= want_.size() || want_[v] == (on ? 1 : 0)) return;
    want_[v] = on ? 1 : 0;
    for (std::uint32_t k = where_off_[v]; k < where_off_[v + 1]; ++k) {
      const std::size_t c = where_pair_[k] >> 32;
      const std::uint32_t i = std::uint32_t(where_pair_[k]);
      Chart& ch = charts_[c];
      if (!ch.dirty) ch.dirty = true, todo_.push_back(c);
      ch.want[i] = on ? 1 : 0;
      ch.want_count += on ? 1 : std::size_t(-1);
      (on ? ch.add : ch.rem).push_back(i);
      if (ch.on_boundary[i]) {
        ch.want_boundary += on ? 1 : std::uint32_t(-1);
        if (on) ch.boundary_came = true;
      }
    }
  };
  for (std::uint32_t v : went) touch(v, false);
  for (std::uint32_t v : came) touch(v, true);
  if (!all_built_) {  // the first update builds every chart
    for (std::size_t c = 0; c < charts_.size(); ++c)
      if (!charts_[c].dirty) charts_[c].dirty = true, todo_.push_back(c);
    all_built_ = true;
  }
  // Largest first: a big chart started last would finish last.
  std::sort(todo_.begin(), todo_.end(), [&](std::size_t a, std::size_t b) {
    auto cost = [&](std::size_t x) {
      return charts_[x].built ? charts_[x].rem.size() + charts_[x].add.size() : baked_.charts[x].vertices.size();
    };
    const std::size_t sa = cost(a), sb = cost(b);
    return sa != sb ? sa > sb : a < b;
  });
  parallel_for(executor, todo_.size(), [&](std::size_t k) { update_chart(charts_[todo_[k]], todo_[k]); }, 1);
  // The index list (serial). Most of it going (a big step to a coarser
  // set): a fresh list from the kernels' faces, O(new faces + face
  // capacities); else patched in place, O(changed faces).
  first_bad_ = SIZE_MAX;
  last_changes_ = 0;
  std::size_t going = 0;
  for (std::size_t c : todo_) {
    const DynamicRegular::Log& log = charts_[c].rt.log();
    going += log.rebuilt ? charts_[c].placed : log.destroyed.size();
  }
  if (2 * going > pool_->size()) repack();
  else patch_pool();
  for (std::size_t c : todo_) {
    Chart& ch = charts_[c];
    ch.rt.clear_log();
    ch.rem.clear(), ch.add.clear();
    ch.boundary_came = false;
    ch.dirty = false;
    last_changes_ += ch.changes;
  }
  for (std::size_t c = 0; c < charts_.size() && first_bad_ == SIZE_MAX; ++c)
    if (!charts_[c].problem.empty()) first_bad_ = c;
  last_rebuilt_ = todo_.size();
}

/// The changed charts' faces patched into the list: a chart's new faces take
/// the places its gone faces leave, in place; what is left over is matched
/// across charts, and the holes that remain are closed by moving the last
/// triangles into them.
void ChartRebuilder::patch_pool() {
  holes_.clear(), waiting_.clear();
  // Every chart lets go of its gone faces before any chart places new ones:
  // the cross-chart chord counts never see an overlap that is only transient.
  for (std::size_t c : todo_) {
    Chart& ch = charts_[c];
    const DynamicRegular::Log& log = ch.rt.log();
    ch.freed.clear();
    auto release = [&](std::uint32_t f) {
      if (f >= ch.fpos.size() || ch.fpos[f] == kNone) return;
      const std::uint32_t pos = ch.fpos[f];
      if (ch.fchord[f]) count_chords(pool_->at(pos), ch.fchord[f], -1, c);
      ch.fpos[f] = kNone;
      --ch.placed;
      ch.freed.push_back(pos);
    };
    if (log.rebuilt) {
      for (std::uint32_t f = 0; f < ch.fpos.size(); ++f) release(f);
    } else {
      for (std::uint32_t f : log.destroyed) release(f);
    }
  }
  for (std::size_t c : todo_) {
    Chart& ch = charts_[c];
    const DynamicRegular::Log& log = ch.rt.log();
    auto put = [&](std::uint32_t f) {
      if (!ch.freed.empty()) place(c, f, &ch.freed);
      else waiting_.push_back((std::uint64_t(c) << 32) | f);
    };
    if (log.rebuilt) {
      ch.fpos.assign(ch.rt.face_capacity(), kNone), ch.fchord.assign(ch.rt.face_capacity(), 0);
      for (std::uint32_t f = 0; f < ch.rt.face_capacity(); ++f) put(f);
    } else {
      if (ch.fpos.size() < ch.rt.face_capacity())
        ch.fpos.resize(ch.rt.face_capacity(), kNone), ch.fchord.resize(ch.rt.face_capacity(), 0);
      for (std::uint32_t f : log.created) put(f);
    }
    holes_.insert(holes_.end(), ch.freed.begin(), ch.freed.end());
    ch.freed.clear();
  }
  for (std::uint64_t w : waiting_) place(w >> 32, std::uint32_t(w), holes_.empty() ? nullptr : &holes_);
  close_holes();
}

const std::vector<Tri>& ChartRebuilder::rebuild(std::span<const std::uint8_t> kept, Executor* executor) {
  update(kept, executor);
  all_.clear();
  for (const auto& tris : chart_triangles()) all_.insert(all_.end(), tris.begin(), tris.end());
  return all_;
}

const std::vector<std::vector<Tri>>& ChartRebuilder::chart_triangles() const {
  per_chart_.resize(charts_.size());
  for (std::size_t c = 0; c < charts_.size(); ++c)
    charts_[c].rt.triangles(baked_.charts[c].vertices, per_chart_[c]);
  return per_chart_;
}

}  // namespace rtm
