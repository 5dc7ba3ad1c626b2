// The runtime's regular-triangulation kernel (core/regular.h; docs/DESIGN.md
// "The runtime kernel"). Written here; permissive. Layout in the style of
// CGAL's Triangulation_data_structure_2, as plain arrays: face f has vertices
// V[3f..3f+2] counter-clockwise and neighbours N[3f..3f+2], N[3f+i] across
// the edge opposite V[3f+i]; an infinite vertex (id n) closes the hull, so a
// hull edge a -> b (interior on its left) borders the infinite face
// (inf, b, a). Every decision is an exact, perturbed predicate
// (core/predicates.h).
#include "rt_mesh/core/regular.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <string>

#include "rt_mesh/core/predicates.h"

namespace rtm {
namespace {

constexpr std::uint32_t kNone = UINT32_MAX;
inline int ccw(int i) { return i == 2 ? 0 : i + 1; }
inline int cw(int i) { return i == 0 ? 2 : i - 1; }

/// Hilbert index of (x, y) in [0, 2^16)^2 (the classic rotate-and-flip walk).
std::uint32_t hilbert(std::uint32_t x, std::uint32_t y) {
  std::uint32_t d = 0;
  for (std::uint32_t s = 1u << 15; s > 0; s >>= 1) {
    const std::uint32_t rx = (x & s) ? 1 : 0, ry = (y & s) ? 1 : 0;
    d += s * s * ((3 * rx) ^ ry);
    if (ry == 0) {
      if (rx == 1) x = 0xffff - x, y = 0xffff - y;
      std::swap(x, y);
    }
  }
  return d;
}

std::string str(std::size_t v) { return std::to_string(v); }

}  // namespace

// ---------------------------------------------------------------- regular_fill

bool regular_fill(std::span<const std::uint32_t> polygon, std::span<const Vec2> P, std::span<const double> W,
                  std::vector<Tri>& out, std::vector<std::uint32_t>& p) {
  const std::size_t k = polygon.size();
  if (k < 3) return false;
  p.assign(polygon.begin(), polygon.end());
  while (p.size() > 3) {
    const std::size_t m = p.size();
    std::size_t pick = SIZE_MAX;
    for (std::size_t i = 0; i < m && pick == SIZE_MAX; ++i) {
      const std::uint32_t a = p[(i + m - 1) % m], b = p[i], c = p[(i + 1) % m];
      if (orientation(P[a], P[b], P[c]) <= 0) continue;
      // Empty against every vertex of the original polygon (clipped ones too:
      // a triangle of the fill is empty against all of them).
      bool empty = true;
      for (std::size_t j = 0; j < k && empty; ++j) {
        const std::uint32_t q = polygon[j];
        if (q == a || q == b || q == c) continue;
        empty = power_test_perturbed(P[a], W[a], P[b], W[b], P[c], W[c], P[q], W[q]) > 0;
      }
      if (empty) pick = i;
    }
    if (pick == SIZE_MAX) return false;
    out.push_back({p[(pick + m - 1) % m], p[pick], p[(pick + 1) % m]});
    p.erase(p.begin() + std::ptrdiff_t(pick));
  }
  if (orientation(P[p[0]], P[p[1]], P[p[2]]) <= 0) return false;
  out.push_back({p[0], p[1], p[2]});
  return true;
}

// ---------------------------------------------------------------- the kernel

struct DynamicRegular::Impl {
  std::uint32_t n = 0;  // points; the infinite vertex is n
  std::vector<Vec2> P;
  std::vector<double> W;

  // The triangulation.
  std::vector<std::uint32_t> V, N;  // 3 per face
  std::vector<std::uint32_t> free_faces;
  std::vector<std::uint32_t> vface;  // per vertex (n + 1): an incident face, kNone if not a vertex
  std::vector<std::uint8_t> state;   // per point: 0 absent, 1 vertex, 2 hidden
  std::vector<std::uint32_t> hidden_list, hidden_at;
  std::size_t asked = 0, vertices = 0, finite = 0;
  bool two_d = false;          // holds a 2D triangulation (else: no faces, asked points only)
  std::uint32_t any_face = kNone;  // a live face, for walks

  // The seed (full detail), its full-detail neighbours (insertion hints).
  bool seeded = false;
  std::vector<std::uint32_t> adj_off, adj;

  // Spatial order (lazy).
  std::vector<std::uint32_t> order, rank;

  // Scratch.
  std::vector<std::uint32_t> fmark;  // per face: epoch
  std::uint32_t fepoch = 0;
  std::vector<std::uint32_t> vmark, vpos;  // per vertex: epoch, position in the current polygon
  std::uint32_t vepoch = 0;
  std::vector<std::uint32_t> start;  // per vertex: the new face whose boundary edge starts there
  std::vector<std::uint32_t> stack, cavity, bface, bedge, link, lfaces, lout, chain, hullv, pocket, scratch;
  std::vector<Tri> fill;
  struct Half {
    std::uint32_t a, b, face;
    int edge;
  };
  std::vector<Half> halves;
  struct Edge {
    std::uint32_t a, b, outside;
    int back;
  };
  std::vector<Edge> edges;
  std::vector<int> back;
  bool has_dups = false;  // two points share a position (tampered data): every change rebuilds
  bool dups_known = false;  // has_dups decided (by a seed, or with the spatial order)
  bool dup_found = false;   // an insertion met a duplicate position just now: rebuild
  std::vector<std::uint32_t> batch;
  std::uint64_t rng = 0x9E3779B97F4A7C15ull;

  Log log;  // faces are logged until something rebuilds everything (log.rebuilt)

  // ---------------------------------------------------------- basics
  bool inf_face(std::uint32_t f) const { return V[3 * f] == n || V[3 * f + 1] == n || V[3 * f + 2] == n; }
  int index_in(std::uint32_t f, std::uint32_t v) const {
    return V[3 * f] == v ? 0 : (V[3 * f + 1] == v ? 1 : (V[3 * f + 2] == v ? 2 : -1));
  }
  int neighbour_index(std::uint32_t f, std::uint32_t g) const {
    return N[3 * f] == g ? 0 : (N[3 * f + 1] == g ? 1 : (N[3 * f + 2] == g ? 2 : -1));
  }
  std::uint32_t next_rand() {
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return std::uint32_t(rng >> 32);
  }
  std::uint32_t new_face(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    std::uint32_t f;
    if (!free_faces.empty()) {
      f = free_faces.back();
      free_faces.pop_back();
    } else {
      f = std::uint32_t(V.size() / 3);
      V.resize(V.size() + 3);
      N.resize(N.size() + 3);
    }
    V[3 * f] = a, V[3 * f + 1] = b, V[3 * f + 2] = c;
    N[3 * f] = N[3 * f + 1] = N[3 * f + 2] = kNone;
    if (a != n && b != n && c != n) {
      ++finite;
      if (!log.rebuilt) {
        log.created.push_back(f);
        log.touched.push_back(a), log.touched.push_back(b), log.touched.push_back(c);
      }
    } else if (!log.rebuilt) {  // a new hull edge: its ends are hull vertices now
      for (std::uint32_t v : {a, b, c})
        if (v != n) log.hull.push_back(v);
    }
    any_face = f;
    return f;
  }
  void kill_face(std::uint32_t f) {
    if (!inf_face(f)) {
      --finite;
      if (!log.rebuilt) log.destroyed.push_back(f);
    }
    V[3 * f] = V[3 * f + 1] = V[3 * f + 2] = kNone;
    free_faces.push_back(f);
  }
  void clear_faces() {
    V.clear(), N.clear(), free_faces.clear(), fmark.clear();
    std::fill(vface.begin(), vface.end(), kNone);
    finite = 0, vertices = 0, any_face = kNone, two_d = false;
  }
  void begin_rebuild() {
    log.rebuilt = true;
    log.created.clear(), log.destroyed.clear(), log.touched.clear(), log.hull.clear();
  }
  void hide(std::uint32_t p) {
    state[p] = 2;
    if (hidden_at.empty()) hidden_at.assign(n, kNone);  // hidden points are rare: allocated when one appears
    hidden_at[p] = std::uint32_t(hidden_list.size());
    hidden_list.push_back(p);
  }
  void unhide(std::uint32_t p) {
    const std::uint32_t at = hidden_at[p], last = hidden_list.back();
    hidden_list[at] = last, hidden_at[last] = at;
    hidden_list.pop_back();
    hidden_at[p] = kNone;
    state[p] = 0;
  }
  std::uint32_t new_fepoch() {
    if (++fepoch == 0) std::fill(fmark.begin(), fmark.end(), 0), fepoch = 1;
    return fepoch;
  }
  std::uint32_t new_vepoch() {
    if (vmark.empty()) vmark.assign(n + 1, 0), vpos.assign(n + 1, 0), start.assign(n + 1, kNone);
    if (++vepoch == 0) std::fill(vmark.begin(), vmark.end(), 0), vepoch = 1;
    return vepoch;
  }
  /// Per-point and per-face scratch, allocated at the first insertion or
  /// removal (a seeded chart shown at full detail never needs them).
  void ensure_scratch() {
    if (vmark.empty()) vmark.assign(n + 1, 0), vpos.assign(n + 1, 0), start.assign(n + 1, kNone);
    if (fmark.size() < V.size() / 3) fmark.resize(V.size() / 3, 0);
  }

  void init(std::uint32_t count) {
    n = count;
    vface.assign(n + 1, kNone);
    state.assign(n, 0);

  }

  // ---------------------------------------------------------- predicates on faces
  /// Whether point p conflicts with face f (its lifted point lies below the
  /// face's plane; for an infinite face: p strictly beyond the hull edge, or
  /// on it between its ends and below the lifted edge).
  bool conflict(std::uint32_t f, std::uint32_t p) const {
    const std::uint32_t* v = &V[3 * f];
    const int i = v[0] == n ? 0 : (v[1] == n ? 1 : (v[2] == n ? 2 : -1));
    if (i < 0) return power_test_perturbed(P[v[0]], W[v[0]], P[v[1]], W[v[1]], P[v[2]], W[v[2]], P[p], W[p]) < 0;
    const std::uint32_t a = v[ccw(i)], b = v[cw(i)];
    const int o = orientation(P[a], P[b], P[p]);
    if (o != 0) return o > 0;
    const bool use_x = P[a].x != P[b].x;
    const double pa = use_x ? P[a].x : P[a].y, pb = use_x ? P[b].x : P[b].y, pp = use_x ? P[p].x : P[p].y;
    if (!(std::min(pa, pb) < pp && pp < std::max(pa, pb))) return false;
    return power_test_collinear(P[a], W[a], P[b], W[b], P[p], W[p]) < 0;
  }

  // ---------------------------------------------------------- locate
  /// A face holding p: a finite face with p inside or on its boundary, or an
  /// infinite face whose hull edge has p strictly beyond it.
  std::uint32_t locate(std::uint32_t p, std::uint32_t f) {
    if (f == kNone || V[3 * f] == kNone) f = any_face;
    if (inf_face(f)) f = N[3 * f + index_in(f, n)];
    const Vec2 q = P[p];
    std::uint32_t prev = kNone;
    int r = 0;
    const std::size_t cap = 8 * (V.size() / 3) + 64;
    for (std::size_t steps = 0; steps < cap; ++steps) {
      const std::uint32_t* v = &V[3 * f];
      // The edges in turn from the one after the entry edge (every few steps
      // from a random one: a visibility walk in a regular triangulation ends,
      // the randomness only guards against long detours).
      if ((steps & 7) == 7) r = int(next_rand() % 3);
      bool moved = false;
      for (int k = 0; k < 3; ++k) {
        const int e = (r + k) % 3;
        const std::uint32_t g = N[3 * f + e];
        if (g == prev) continue;
        if (orientation(P[v[ccw(e)]], P[v[cw(e)]], q) < 0) {
          if (inf_face(g)) return g;
          prev = f, f = g, moved = true;
          const int back = neighbour_index(g, prev);
          r = back < 0 ? 0 : ccw(back);
          break;
        }
      }
      if (!moved) return f;
    }
    // Not reached for a regular triangulation (its in-front-of relation is
    // acyclic); a scan as a last resort.
    for (std::uint32_t g = 0; g < V.size() / 3; ++g) {
      if (V[3 * g] == kNone || inf_face(g)) continue;
      const std::uint32_t* v = &V[3 * g];
      if (orientation(P[v[0]], P[v[1]], q) >= 0 && orientation(P[v[1]], P[v[2]], q) >= 0 &&
          orientation(P[v[2]], P[v[0]], q) >= 0)
        return g;
    }
    for (std::uint32_t g = 0; g < V.size() / 3; ++g)
      if (V[3 * g] != kNone && inf_face(g) && conflict(g, p)) return g;
    return f;
  }

  /// Start face for locating p: a face of a full-detail neighbour that is a vertex now.
  std::uint32_t hint_for(std::uint32_t p, std::uint32_t fallback) const {
    // A full-detail neighbour that is a vertex now, else one two steps away.
    if (!adj_off.empty()) {
      for (std::uint32_t k = adj_off[p]; k < adj_off[p + 1]; ++k)
        if (state[adj[k]] == 1) return vface[adj[k]];
      for (std::uint32_t k = adj_off[p]; k < adj_off[p + 1]; ++k)
        for (std::uint32_t j = adj_off[adj[k]]; j < adj_off[adj[k] + 1]; ++j)
          if (state[adj[j]] == 1) return vface[adj[j]];
    }
    return fallback;
  }

  // ---------------------------------------------------------- insertion
  /// Inserts asked point p (state 0) into a 2D triangulation. Returns a face
  /// at p (or kNone if p is hidden).
  std::uint32_t insert_2d(std::uint32_t p, std::uint32_t hint) {
    std::uint32_t f = locate(p, hint);
    if (!inf_face(f))  // the same position as a vertex: tampered data; the caller rebuilds with has_dups
      for (int k = 0; k < 3; ++k)
        if (P[V[3 * f + k]] == P[p]) {
          if (!has_dups) has_dups = dups_known = dup_found = true;
          hide(p);
          return kNone;
        }
    if (!conflict(f, p)) {
      hide(p);
      return kNone;
    }
    // The conflict region, by a search over neighbours from f.
    ensure_scratch();
    const std::uint32_t ep = new_fepoch();
    cavity.clear(), stack.clear(), bface.clear(), bedge.clear();
    fmark[f] = ep;
    stack.push_back(f);
    while (!stack.empty()) {
      const std::uint32_t g = stack.back();
      stack.pop_back();
      cavity.push_back(g);
      for (int e = 0; e < 3; ++e) {
        const std::uint32_t h = N[3 * g + e];
        if (fmark[h] == ep) continue;
        if (conflict(h, p)) {
          fmark[h] = ep;
          stack.push_back(h);
        } else {
          bface.push_back(g), bedge.push_back(std::uint32_t(e));
        }
      }
    }
    // Vertices of the region not on its boundary become hidden. A disk of c
    // faces with h inner vertices has c + 2 - 2h boundary edges: none unless
    // the count says so.
    if (bface.size() != cavity.size() + 2) {
    const std::uint32_t ve = new_vepoch();
    for (std::size_t k = 0; k < bface.size(); ++k) {
      const std::uint32_t g = bface[k];
      const int e = int(bedge[k]);
      vmark[V[3 * g + ccw(e)]] = ve;
    }
    for (std::uint32_t g : cavity)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t v = V[3 * g + k];
        if (v == n || vmark[v] == ve) continue;
        vmark[v] = ve;
        vface[v] = kNone;
        --vertices;
        hide(v);
        if (!log.rebuilt) log.touched.push_back(v);
      }
    }
    // The star of p: one face per boundary edge a -> b, (p, a, b).
    edges.clear();
    for (std::size_t k = 0; k < bface.size(); ++k) {
      const std::uint32_t g = bface[k];
      const int e = int(bedge[k]);
      const std::uint32_t h = N[3 * g + e];
      edges.push_back({V[3 * g + ccw(e)], V[3 * g + cw(e)], h, neighbour_index(h, g)});
    }
    for (std::uint32_t g : cavity) kill_face(g);
    std::uint32_t last = kNone;
    for (const Edge& e : edges) {
      const std::uint32_t F = new_face(p, e.a, e.b);
      N[3 * F] = e.outside;
      N[3 * e.outside + e.back] = F;
      start[e.a] = F;
      vface[e.a] = F;
      last = F;
    }
    for (const Edge& e : edges) {
      const std::uint32_t F = start[e.a], G = start[e.b];
      N[3 * F + 1] = G;  // across (b, p)
      N[3 * G + 2] = F;  // across (p, b) seen from G = (p, b, c)
    }
    vface[p] = last;
    state[p] = 1;
    ++vertices;
    return last;
  }

  // ---------------------------------------------------------- removal
  /// Replaces the faces `lfaces` (the star of a removed vertex, in link
  /// order) by `fill`, a triangulation of the polygon `link` (vertex ids,
  /// the infinite one included), whose edge j = (link[j], link[j+1]) borders
  /// lout[j] outside.
  void replace_star() {
    const std::size_t k = link.size();
    const std::uint32_t ve = new_vepoch();
    for (std::size_t j = 0; j < k; ++j) vmark[link[j]] = ve, vpos[link[j]] = std::uint32_t(j);
    // Back indices of the outside faces, before the star goes.
    back.resize(k);
    for (std::size_t j = 0; j < k; ++j) back[j] = neighbour_index(lout[j], lfaces[j]);
    for (std::uint32_t g : lfaces) kill_face(g);
    halves.clear();
    for (const Tri& t : fill) {
      const std::uint32_t F = new_face(t[0], t[1], t[2]);
      for (int i = 0; i < 3; ++i) {
        const std::uint32_t a = t[std::size_t(ccw(i))], b = t[std::size_t(cw(i))];  // the edge opposite i
        vface[a] = F;
        const std::uint32_t j = vpos[a];
        if (vmark[a] == ve && vmark[b] == ve && link[(j + 1) % k] == b) {
          N[3 * F + i] = lout[j];
          N[3 * lout[j] + back[j]] = F;
          continue;
        }
        bool found = false;
        for (Half& h : halves)
          if (h.a == b && h.b == a && h.face != kNone) {
            N[3 * F + i] = h.face;
            N[3 * h.face + h.edge] = F;
            h.face = kNone;
            found = true;
            break;
          }
        if (!found) halves.push_back({a, b, F, i});
      }
    }
  }

  /// Removes vertex v from a 2D triangulation (state 1 -> 0). May rebuild.
  void remove_2d(std::uint32_t v) {
    // The star, counter-clockwise around v: faces (v, link[j], link[j+1]).
    lfaces.clear(), link.clear(), lout.clear();
    const std::uint32_t f0 = vface[v];
    std::uint32_t f = f0;
    bool on_hull = false;
    do {
      const int i = index_in(f, v);
      lfaces.push_back(f);
      link.push_back(V[3 * f + ccw(i)]);
      lout.push_back(N[3 * f + i]);
      if (V[3 * f + ccw(i)] == n) on_hull = true;
      f = N[3 * f + ccw(i)];
    } while (f != f0 && lfaces.size() <= V.size());
    state[v] = 0;
    vface[v] = kNone;
    --vertices;
    if (!log.rebuilt) log.touched.push_back(v);
    if (vertices < 3) return rebuild_from_asked();
    fill.clear();
    if (!on_hull) {
      if (link.size() == 3) {
        fill.push_back({link[0], link[1], link[2]});
      } else if (!regular_fill(link, P, W, fill, scratch)) {
        return rebuild_from_asked();  // not reached for a valid triangulation
      }
      replace_star();
      return;
    }
    // A hull vertex: rotate the link so the infinite vertex is last; the
    // finite chain link[0 .. k-2] runs from b (after v on the hull) to a
    // (before v), counter-clockwise around v.
    const std::size_t k = link.size();
    const std::size_t at = std::size_t(std::find(link.begin(), link.end(), n) - link.begin());
    std::rotate(link.begin(), link.begin() + std::ptrdiff_t((at + 1) % k), link.end());
    std::rotate(lfaces.begin(), lfaces.begin() + std::ptrdiff_t((at + 1) % k), lfaces.end());
    std::rotate(lout.begin(), lout.begin() + std::ptrdiff_t((at + 1) % k), lout.end());
    const std::size_t m = k - 1;  // chain length
    // The new hull from a to b: a convex chain through the chain's points
    // (scan in reverse chain order, dropping right turns).
    hullv.clear();
    for (std::size_t r = 0; r < m; ++r) {
      const std::uint32_t x = std::uint32_t(m - 1 - r);  // chain position
      while (hullv.size() >= 2) {
        const int o = orientation(P[link[hullv[hullv.size() - 2]]], P[link[hullv.back()]], P[link[x]]);
        if (o > 0) break;
        if (o == 0) return rebuild_from_asked();  // collinear hull points: the general path
        hullv.pop_back();
      }
      hullv.push_back(x);
    }
    // Pockets between consecutive hull points, and the infinite faces.
    for (std::size_t j = 0; j + 1 < hullv.size(); ++j) {
      const std::uint32_t hi = hullv[j], lo = hullv[j + 1];  // chain positions, lo < hi
      if (hi - lo >= 2) {
        pocket.assign(link.begin() + lo, link.begin() + hi + 1);
        if (!regular_fill(pocket, P, W, fill, scratch)) return rebuild_from_asked();
      }
      fill.push_back({n, link[lo], link[hi]});
    }
    replace_star();
  }

  // ---------------------------------------------------------- hidden points
  /// After removals: hidden points whose cover went away come back.
  void reinsert_hidden() {
    for (std::size_t k = 0; k < hidden_list.size();) {
      const std::uint32_t h = hidden_list[k];
      if (!two_d) return;
      const std::uint32_t f = locate(h, hint_for(h, any_face));
      bool dup = false;
      if (!inf_face(f))
        for (int i = 0; i < 3; ++i) dup = dup || P[V[3 * f + i]] == P[h];
      if (!dup && conflict(f, h)) {
        unhide(h);
        insert_2d(h, f);
        k = 0;  // the list changed under us; rescan (hidden points are rare)
        continue;
      }
      ++k;
    }
  }

  // ---------------------------------------------------------- fresh builds
  void ensure_order() {
    if (!order.empty() || n == 0) return;
    double lx = INFINITY, ly = INFINITY, hx = -INFINITY, hy = -INFINITY;
    for (const Vec2& p : P) lx = std::min(lx, p.x), ly = std::min(ly, p.y), hx = std::max(hx, p.x), hy = std::max(hy, p.y);
    const double sx = hx > lx ? 65535.0 / (hx - lx) : 0, sy = hy > ly ? 65535.0 / (hy - ly) : 0;
    std::vector<std::uint64_t> key(n);
    for (std::uint32_t i = 0; i < n; ++i) {
      const auto qx = std::uint32_t(std::clamp((P[i].x - lx) * sx, 0.0, 65535.0));
      const auto qy = std::uint32_t(std::clamp((P[i].y - ly) * sy, 0.0, 65535.0));
      key[i] = (std::uint64_t(hilbert(qx, qy)) << 32) | i;
    }
    std::sort(key.begin(), key.end());
    order.resize(n), rank.resize(n);
    for (std::uint32_t k = 0; k < n; ++k) order[k] = std::uint32_t(key[k]), rank[order[k]] = k;
    // Equal positions have equal Hilbert keys: look for them inside each run.
    if (!dups_known) {
      for (std::uint32_t k = 0; k < n && !has_dups;) {
        std::uint32_t e = k + 1;
        while (e < n && (key[e] >> 32) == (key[k] >> 32)) ++e;
        if (e - k > 1) {
          std::vector<Vec2> run;
          for (std::uint32_t j = k; j < e; ++j) run.push_back(P[order[j]]);
          std::sort(run.begin(), run.end(), lex_less);
          has_dups = std::adjacent_find(run.begin(), run.end()) != run.end();
        }
        k = e;
      }
      dups_known = true;
    }
  }

  /// Builds the triangulation of the asked points afresh by insertion in
  /// Hilbert order (state: 1 and 2 are asked; all become 0, then placed).
  void rebuild_from_asked() {
    begin_rebuild();
    ensure_order();
    batch.clear();
    for (std::uint32_t i : order)
      if (state[i] != 0) batch.push_back(i);
    for (std::uint32_t h : hidden_list) hidden_at[h] = kNone;
    hidden_list.clear();
    for (std::uint32_t i : batch) state[i] = 0;
    clear_faces();
    std::vector<std::uint32_t> pts;
    pts.swap(batch);
    build_by_insertion(pts);
    batch.swap(pts);
  }

  void build_by_insertion(std::vector<std::uint32_t>& pts, bool hinted = false) {
    V.reserve(3 * (2 * pts.size() + 8)), N.reserve(3 * (2 * pts.size() + 8)), fmark.reserve(2 * pts.size() + 8);
    if (has_dups) {
      // One point per position: the largest weight (CGAL keeps the heavier
      // one; on a tie the smaller id here), the others hidden.
      thread_local std::vector<std::uint32_t> byp;
      byp = pts;
      std::sort(byp.begin(), byp.end(), [&](std::uint32_t a, std::uint32_t b) {
        if (P[a] == P[b]) return W[a] != W[b] ? W[a] > W[b] : a < b;
        return lex_less(P[a], P[b]);
      });
      for (std::size_t k = 1; k < byp.size(); ++k)
        if (P[byp[k]] == P[byp[k - 1]]) state[byp[k]] = 3;  // marked: dominated
      std::size_t w = 0;
      for (std::uint32_t i : pts)
        if (state[i] == 3) state[i] = 0, hide(i);
        else pts[w++] = i;
      pts.resize(w);
    }
    // The first triangle: two distinct positions and a third off their line.
    std::uint32_t a = kNone, b = kNone, c = kNone;
    for (std::uint32_t i : pts) {
      if (a == kNone) a = i;
      else if (b == kNone) {
        if (!(P[i] == P[a])) b = i;
      } else if (orientation(P[a], P[b], P[i]) != 0) {
        c = i;
        break;
      }
    }
    if (c == kNone) {  // fewer than three points spanning the plane: no faces, all asked
      for (std::uint32_t h : hidden_list) hidden_at[h] = kNone;
      hidden_list.clear();
      for (std::uint32_t i : pts) state[i] = 2;
      for (std::uint32_t i = 0; i < n && !hidden_at.empty(); ++i)
        if (state[i] == 2) hidden_at[i] = kNone;
      two_d = false;
      return;
    }
    if (orientation(P[a], P[b], P[c]) < 0) std::swap(b, c);
    const std::uint32_t f = new_face(a, b, c);
    const std::uint32_t ga = new_face(n, c, b), gb = new_face(n, a, c), gc = new_face(n, b, a);
    // f's neighbours: opposite a = (b,c) -> ga, opposite b = (c,a) -> gb, opposite c = (a,b) -> gc.
    N[3 * f] = ga, N[3 * f + 1] = gb, N[3 * f + 2] = gc;
    // ga = (inf, c, b): opposite inf -> f; opposite c = (b, inf) -> gc; opposite b = (inf, c) -> gb.
    N[3 * ga] = f, N[3 * ga + 1] = gc, N[3 * ga + 2] = gb;
    // gb = (inf, a, c): opposite a = (c, inf) -> ga; opposite c = (inf, a) -> gc.
    N[3 * gb] = f, N[3 * gb + 1] = ga, N[3 * gb + 2] = gc;
    // gc = (inf, b, a): opposite b = (a, inf) -> gb; opposite a = (inf, b) -> ga.
    N[3 * gc] = f, N[3 * gc + 1] = gb, N[3 * gc + 2] = ga;
    vface[a] = vface[b] = vface[c] = f;
    vface[n] = ga;
    state[a] = state[b] = state[c] = 1;
    vertices = 3;
    two_d = true;
    std::uint32_t hint = f;
    for (std::uint32_t i : pts) {
      if (i == a || i == b || i == c || state[i] != 0) continue;
      const std::uint32_t g = insert_2d(i, hinted ? hint_for(i, hint) : hint);
      if (g != kNone) hint = g;
    }
    if (dup_found) {  // now has_dups: again, one point per position
      dup_found = false;
      rebuild_from_asked();
    }
  }

  // ---------------------------------------------------------- changes
  std::size_t apply(std::span<const std::uint32_t> removed, std::span<const std::uint32_t> added) {
    std::size_t changes = 0;
    // Removals first (the triangulation only shrinks), then the points they
    // uncovered, then insertions in Hilbert order, each from a hint.
    if (has_dups) {  // tampered data: no incremental path
      for (std::uint32_t v : removed)
        if (v < n && state[v] != 0) state[v] = 4, ++changes, --asked;  // 4: leaving
      for (std::uint32_t v : added)
        if (v < n && state[v] == 0) state[v] = 5, ++changes, ++asked;  // 5: coming
      for (std::uint32_t i = 0; i < n; ++i) state[i] = state[i] == 4 ? 0 : (state[i] == 5 ? 2 : state[i]);
      if (changes) rebuild_from_asked();
      return changes;
    }
    for (std::uint32_t v : removed) {
      if (v >= n || state[v] == 0) continue;
      ++changes;
      --asked;
      if (!two_d) {
        state[v] = 0;
        continue;
      }
      if (state[v] == 2) {
        unhide(v);
        continue;
      }
      remove_2d(v);
    }
    if (two_d && !hidden_list.empty() && changes > 0) reinsert_hidden();
    batch.clear();
    for (std::uint32_t v : added)
      if (v < n && state[v] == 0) batch.push_back(v);
    // Without full-detail hints, a spatial order keeps the walks short; with
    // them each point starts next to itself.
    if (batch.size() > 16 && adj_off.empty()) {
      ensure_order();
      std::sort(batch.begin(), batch.end(), [&](std::uint32_t a, std::uint32_t b) { return rank[a] < rank[b]; });
    }
    std::uint32_t hint = any_face;
    for (std::uint32_t v : batch) {
      if (state[v] != 0) continue;  // listed twice
      ++changes;
      ++asked;
      if (!two_d) {
        state[v] = 2;  // asked; placed by the rebuild below (not in the hidden list)
        if (!hidden_at.empty()) hidden_at[v] = kNone;
        continue;
      }
      const std::uint32_t g = insert_2d(v, hint_for(v, hint));
      if (g != kNone) hint = g;
    }
    if (!two_d && asked >= 3 && changes) rebuild_from_asked();  // flat so far: maybe 2D now
    if (dup_found) dup_found = false, rebuild_from_asked();  // a duplicate position met: has_dups now
    return changes;
  }
};

// ---------------------------------------------------------------- public API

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

Status DynamicRegular::seed(std::span<const Tri> tris) {
  Impl& d = *impl_;
  const std::uint32_t n = d.n;
  d.seeded = false;
  auto fail = [&](std::string why) -> Status {
    d.clear_faces();
    std::fill(d.state.begin(), d.state.end(), std::uint8_t(0));
    for (std::uint32_t h : d.hidden_list) d.hidden_at[h] = kNone;
    d.hidden_list.clear();
    d.asked = 0;
    d.adj_off.clear(), d.adj.clear();
    return make_error(std::move(why));
  };
  if (n < 3 || tris.empty()) return fail("fewer than 3 points or no triangles");
  // Counter-clockwise, in range, and the directed edges of each vertex (CSR).
  // Scratch reused across calls on this thread (one chart after another).
  thread_local std::vector<std::uint32_t> off, fill, bnext, bface, inf_of;
  off.assign(n + 1, 0);
  for (std::size_t t = 0; t < tris.size(); ++t) {
    const Tri& T = tris[t];
    for (std::uint32_t v : T)
      if (v >= n) return fail("triangle " + str(t) + ": vertex " + str(v) + " out of range");
    if (T[0] == T[1] || T[1] == T[2] || T[0] == T[2]) return fail("triangle " + str(t) + " repeats a vertex");
    if (orientation(d.P[T[0]], d.P[T[1]], d.P[T[2]]) <= 0)
      return fail("triangle (" + str(T[0]) + "," + str(T[1]) + "," + str(T[2]) + ") is not counter-clockwise");
    for (std::uint32_t v : T) ++off[v + 1];
  }
  for (std::uint32_t v = 0; v < n; ++v) {
    if (off[v + 1] == 0) return fail("point " + str(v) + " is in no triangle");
    off[v + 1] += off[v];
  }
  // out[v]: (target of the edge leaving v in a triangle, the triangle, its index of v)
  struct Out {
    std::uint32_t to, face;
    int at;
  };
  thread_local std::vector<Out> out;
  out.resize(off[n]);
  {
    fill.assign(off.begin(), off.end() - 1);
    for (std::uint32_t t = 0; t < tris.size(); ++t)
      for (int i = 0; i < 3; ++i) out[fill[tris[t][std::size_t(i)]]++] = {tris[t][std::size_t(ccw(i))], t, i};
  }
  d.clear_faces();
  d.begin_rebuild();
  const std::uint32_t F = std::uint32_t(tris.size());
  d.V.reserve(3 * (std::size_t(F) + n + 8)), d.N.reserve(3 * (std::size_t(F) + n + 8));  // + the infinite faces
  d.V.resize(3 * F);
  d.N.assign(3 * F, kNone);
  for (std::uint32_t t = 0; t < F; ++t)
    for (int i = 0; i < 3; ++i) d.V[3 * t + i] = tris[t][std::size_t(i)];
  d.finite = F;
  // Twins: the edge a -> b of face t (opposite index cw(i) of a = t[i]) meets b -> a.
  bnext.assign(n, kNone), bface.assign(n, kNone);  // boundary a -> b: next, its face
  std::size_t boundary = 0, interior_halves = 0;
  for (std::uint32_t a = 0; a < n; ++a)
    for (std::uint32_t k = off[a]; k < off[a + 1]; ++k) {
      const std::uint32_t b = out[k].to, t = out[k].face;
      const int opp = cw(out[k].at);  // the index opposite edge (a, b) in t
      // The twin b -> a, once at most (a directed edge twice shows here from
      // its twin's side, or as a point on the boundary twice).
      std::uint32_t twin = kNone, twins = 0;
      int twin_opp = -1;
      for (std::uint32_t k2 = off[b]; k2 < off[b + 1]; ++k2)
        if (out[k2].to == a) twin = out[k2].face, twin_opp = cw(out[k2].at), ++twins;
      if (twins > 1) return fail("edge (" + str(b) + "," + str(a) + ") is in two triangles with one orientation");
      if (twin == kNone) {
        if (bnext[a] != kNone) return fail("point " + str(a) + " is on the boundary twice (pinched)");
        bnext[a] = b, bface[a] = t;
        ++boundary;
        continue;
      }
      d.N[3 * t + opp] = twin;
      ++interior_halves;
      // Local regularity, once per edge: the twin's far vertex against t.
      if (a < b) {
        const std::uint32_t q = d.V[3 * twin + twin_opp];
        const std::uint32_t* v = &d.V[3 * t];
        if (d.P[q] == d.P[v[opp]]) return fail("points " + str(q) + " and " + str(v[opp]) + " coincide");
        if (power_test_perturbed(d.P[v[0]], d.W[v[0]], d.P[v[1]], d.W[v[1]], d.P[v[2]], d.W[v[2]], d.P[q], d.W[q]) < 0)
          return fail("edge (" + str(a) + "," + str(b) + ") is not locally regular");
      }
    }
  // The boundary: one cycle, strictly convex.
  std::uint32_t b0 = kNone;
  for (std::uint32_t v = 0; v < n && b0 == kNone; ++v)
    if (bnext[v] != kNone) b0 = v;
  if (b0 == kNone || boundary < 3) return fail("the triangles have no boundary of 3 or more edges");
  std::size_t len = 0;
  std::uint32_t v = b0;
  do {
    const std::uint32_t w = bnext[v];
    if (w == kNone || bnext[w] == kNone) return fail("the boundary is not a closed loop at point " + str(v));
    if (orientation(d.P[v], d.P[w], d.P[bnext[w]]) <= 0)
      return fail("the boundary is not strictly convex at point " + str(w));
    v = w;
    ++len;
  } while (v != b0 && len <= boundary);
  if (v != b0 || len != boundary)
    return fail("the boundary has " + str(boundary) + " edges in more than one loop (from point " + str(b0) + ")");
  // Euler characteristic of a disk: V - E + F = 1.
  const std::size_t E = boundary + interior_halves / 2;
  if (std::size_t(n) + F != E + 1) return fail("not a disk (Euler characteristic " + std::to_string(long(n) - long(E) + long(F)) + ")");
  // Infinite faces along the boundary: a -> b gives (inf, b, a).
  inf_of.assign(n, kNone);
  for (std::uint32_t a = 0; a < n; ++a)
    if (bnext[a] != kNone) {
      const std::uint32_t b = bnext[a], t = bface[a];
      const std::uint32_t I = std::uint32_t(d.V.size() / 3);
      d.V.push_back(n), d.V.push_back(b), d.V.push_back(a);
      d.N.push_back(t), d.N.push_back(kNone), d.N.push_back(kNone);
      const int ia = d.index_in(t, a);
      d.N[3 * t + cw(ia)] = I;  // the edge a -> b is opposite the third vertex
      inf_of[a] = I;
    }
  for (std::uint32_t a = 0; a < n; ++a)
    if (bnext[a] != kNone) {
      const std::uint32_t I = inf_of[a], K = inf_of[bnext[a]];  // K = (inf, c, b) for b -> c
      d.N[3 * I + 2] = K;  // I = (inf, b, a): opposite a is (inf, b)
      d.N[3 * K + 1] = I;  // K: opposite c is (b, inf)
    }
  for (std::uint32_t f = 0; f < d.V.size() / 3; ++f)
    for (int i = 0; i < 3; ++i) d.vface[d.V[3 * f + i]] = f;
  d.two_d = true;
  d.any_face = 0;
  d.has_dups = false, d.dups_known = true;  // a valid triangulation of all points: no two share a position
  d.seeded = true;
  for (std::uint32_t h : d.hidden_list) d.hidden_at[h] = kNone;
  d.hidden_list.clear();
  std::fill(d.state.begin(), d.state.end(), std::uint8_t(1));
  d.vertices = d.asked = n;
  return {};
}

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

Status DynamicRegular::validate() const {
  const Impl& d = *impl_;
  const std::uint32_t n = d.n;
  std::size_t asked = 0, vertices = 0;
  for (std::uint32_t i = 0; i < n; ++i) asked += d.state[i] != 0, vertices += d.state[i] == 1;
  if (asked != d.asked) return make_error("asked count " + str(d.asked) + ", counted " + str(asked));
  if (!d.two_d) {
    if (!d.V.empty() && d.finite) return make_error("flat triangulation with faces");
    return {};
  }
  if (vertices != d.vertices) return make_error("vertex count " + str(d.vertices) + ", counted " + str(vertices));
  std::size_t finite = 0, live = 0;
  for (std::uint32_t f = 0; f < d.V.size() / 3; ++f) {
    if (d.V[3 * f] == kNone) continue;
    ++live;
    const std::uint32_t* v = &d.V[3 * f];
    for (int i = 0; i < 3; ++i) {
      if (v[i] > n) return make_error("face " + str(f) + ": vertex out of range");
      if (v[i] < n && d.state[v[i]] != 1) return make_error("face " + str(f) + ": vertex " + str(v[i]) + " is not a vertex");
      const std::uint32_t g = d.N[3 * f + i];
      if (g == kNone || g >= d.V.size() / 3 || d.V[3 * g] == kNone) return make_error("face " + str(f) + ": bad neighbour");
      const int j = d.neighbour_index(g, f);
      if (j < 0) return make_error("face " + str(f) + ": neighbour " + str(g) + " does not point back");
      if (d.V[3 * g + ccw(j)] != v[cw(i)] || d.V[3 * g + cw(j)] != v[ccw(i)])
        return make_error("faces " + str(f) + " and " + str(g) + " disagree on their edge");
    }
    if (d.inf_face(f)) continue;
    ++finite;
    if (orientation(d.P[v[0]], d.P[v[1]], d.P[v[2]]) <= 0) return make_error("face " + str(f) + " is not counter-clockwise");
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t g = d.N[3 * f + i];
      if (d.inf_face(g)) continue;
      const std::uint32_t q = d.V[3 * g + d.neighbour_index(g, f)];
      if (power_test_perturbed(d.P[v[0]], d.W[v[0]], d.P[v[1]], d.W[v[1]], d.P[v[2]], d.W[v[2]], d.P[q], d.W[q]) < 0)
        return make_error("edge opposite " + str(v[i]) + " in face " + str(f) + " is not locally regular");
    }
  }
  if (finite != d.finite) return make_error("finite face count " + str(d.finite) + ", counted " + str(finite));
  if (live + d.free_faces.size() != d.V.size() / 3) return make_error("free list inconsistent");
  for (std::uint32_t i = 0; i <= n; ++i) {
    if (i < n && d.state[i] != 1) continue;
    const std::uint32_t f = d.vface[i];
    if (f == kNone || d.V[3 * f] == kNone || d.index_in(f, i) < 0) return make_error("vertex " + str(i) + ": bad incident face");
  }
  // The hull: strictly convex, and Euler's relation for a disk.
  std::vector<std::uint32_t> h;
  hull(h);
  if (h.size() < 3) return make_error("hull of " + str(h.size()) + " vertices");
  for (std::size_t k = 0; k < h.size(); ++k)
    if (orientation(d.P[h[k]], d.P[h[(k + 1) % h.size()]], d.P[h[(k + 2) % h.size()]]) < 0)
      return make_error("hull not convex at " + str(h[(k + 1) % h.size()]));
  if (finite != 2 * vertices - h.size() - 2) return make_error("face count " + str(finite) + " is not 2v - h - 2");
  // Hidden points: in no conflict with the face holding them.
  for (std::uint32_t p : d.hidden_list) {
    if (d.state[p] != 2) return make_error("hidden list holds point " + str(p) + " in state " + str(d.state[p]));
    Impl& m = const_cast<Impl&>(d);
    const std::uint32_t f = m.locate(p, d.any_face);
    bool dup = false;
    if (!d.inf_face(f))
      for (int i = 0; i < 3; ++i) dup = dup || (d.P[d.V[3 * f + i]] == d.P[p] && d.W[d.V[3 * f + i]] >= d.W[p]);
    if (!dup && m.conflict(f, p)) return make_error("hidden point " + str(p) + " conflicts with face " + str(f));
  }
  return {};
}

// ---------------------------------------------------------------- one-shot

namespace {
RegularTriangulation one_shot(DynamicRegular& rt, std::size_t n, std::span<const std::uint32_t> ids) {
  std::vector<std::uint8_t> all(n, 1);
  rt.assign(all);
  RegularTriangulation out;
  out.hidden = rt.hidden();
  out.vertices = rt.size() - out.hidden;
  if (ids.empty()) {
    std::vector<std::uint32_t> identity(n);
    for (std::uint32_t i = 0; i < n; ++i) identity[i] = i;
    rt.triangles(identity, out.triangles);
  } else {
    rt.triangles(ids, out.triangles);
  }
  return out;
}
}  // namespace

RegularTriangulation regular_triangulation(std::span<const Vec2> points, std::span<const double> weights,
                                           std::span<const std::uint32_t> ids) {
  assert(points.size() == weights.size());
  assert(ids.empty() || ids.size() == points.size());
  DynamicRegular rt(points, weights);
  return one_shot(rt, points.size(), ids);
}

RegularTriangulation regular_triangulation(std::span<const float> uv_xy, std::span<const float> weights,
                                           std::span<const std::uint32_t> ids) {
  assert(uv_xy.size() == 2 * weights.size());
  assert(ids.empty() || ids.size() == weights.size());
  DynamicRegular rt(uv_xy, weights);
  return one_shot(rt, weights.size(), ids);
}

}  // namespace rtm
