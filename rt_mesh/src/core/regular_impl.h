// Private to the kernel's translation units (regular.cpp: the public API,
// regular_check.cpp: seeding and validation, regular_move.cpp: moving
// points): DynamicRegular::Impl, the triangulation itself.
//
// The runtime's regular-triangulation kernel (core/regular.h; docs/DESIGN.md
// "The runtime kernel"). Written here; permissive. Layout in the style of
// CGAL's Triangulation_data_structure_2, as plain arrays: face f has vertices
// V[3f..3f+2] counter-clockwise and neighbours N[3f..3f+2], N[3f+i] across
// the edge opposite V[3f+i]; an infinite vertex (id n) closes the hull, so a
// hull edge a -> b (interior on its left) borders the infinite face
// (inf, b, a). Every decision is an exact, perturbed predicate
// (core/predicates.h).
#pragma once

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "rt_mesh/core/predicates.h"
#include "rt_mesh/core/regular.h"

namespace rtm {
namespace regular_detail {

inline constexpr std::uint32_t kNone = UINT32_MAX;
inline int ccw(int i) { return i == 2 ? 0 : i + 1; }
inline int cw(int i) { return i == 0 ? 2 : i - 1; }

/// Hilbert index of (x, y) in [0, 2^16)^2 (the classic rotate-and-flip walk).
inline std::uint32_t hilbert(std::uint32_t x, std::uint32_t y) {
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

inline std::string str(std::size_t v) { return std::to_string(v); }

}  // namespace regular_detail

using regular_detail::ccw;
using regular_detail::cw;
using regular_detail::hilbert;
using regular_detail::kNone;
using regular_detail::str;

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

  // ---------------------------------------------------------- moving points
  /// New coordinates and weights for every point (regular_move.cpp): the
  /// triangulation is kept and repaired by edge flips if it stays a valid
  /// one; else rebuilt from the asked points. Returns whether it was kept.
  bool move_to(std::span<const Vec2> p, std::span<const double> w);
  bool flip_to_regular();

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

}  // namespace rtm
