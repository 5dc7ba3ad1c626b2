// The kernel's checks (core/regular.h): seed() verifies stored full-detail
// faces once (orientation, adjacency, local regularity of every edge) before
// taking them as the triangulation; validate() checks a live triangulation.
#include "regular_impl.h"

namespace rtm {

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

}  // namespace rtm
