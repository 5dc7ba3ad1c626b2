// Moving every point of a live triangulation (DynamicRegular::move): when
// the points move a little (a morph's next t), the faces usually stay a
// valid triangulation and only a few edges stop being locally regular;
// Lawson's flips then restore the regular triangulation exactly, without the
// O(n log n) fresh build. Everything else (a face turned over, a hull that
// stopped being convex, a hidden point, a blocked flip) rebuilds.
#include "regular_impl.h"

namespace rtm {

namespace {
using regular_detail::ccw;
using regular_detail::cw;
}  // namespace

bool DynamicRegular::Impl::flip_to_regular() {
  // Every finite face positive, the hull still convex: then the faces are a
  // triangulation of the hull polygon (an immersed disk with a locally convex
  // boundary is embedded).
  const std::uint32_t faces = std::uint32_t(V.size() / 3);
  for (std::uint32_t f = 0; f < faces; ++f) {
    const std::uint32_t* v = &V[3 * f];
    if (v[0] == kNone) continue;  // dead
    const int i = v[0] == n ? 0 : (v[1] == n ? 1 : (v[2] == n ? 2 : -1));
    if (i < 0) {
      if (orientation(P[v[0]], P[v[1]], P[v[2]]) <= 0) return false;
      continue;
    }
    // (inf, b, a): the hull edge a -> b; the next one b -> c borders the
    // infinite face across (inf, b), opposite a.
    const std::uint32_t b = v[ccw(i)], a = v[cw(i)];
    const std::uint32_t g = N[3 * f + cw(i)];
    const std::uint32_t* u = &V[3 * g];
    std::uint32_t c = kNone;
    for (int k = 0; k < 3; ++k)
      if (u[k] != n && u[k] != b) c = u[k];
    if (c == kNone || orientation(P[a], P[b], P[c]) <= 0) return false;
  }
  // Lawson: flip every finite edge whose far vertex lies inside the power
  // circle of the face; each flip lowers the lifted surface, so it ends, at
  // the regular triangulation when no point has to be hidden.
  stack.clear();
  for (std::uint32_t f = 0; f < faces; ++f)
    if (V[3 * f] != kNone && !inf_face(f))
      for (int i = 0; i < 3; ++i)
        if (N[3 * f + i] > f) stack.push_back(3 * f + std::uint32_t(i));  // each edge once (from its smaller face)
  std::size_t flips = 0;
  const std::size_t max_flips = 16 * std::size_t(faces) + 64;
  while (!stack.empty()) {
    const std::uint32_t e = stack.back();
    stack.pop_back();
    const std::uint32_t f = e / 3;
    const int i = int(e % 3);
    if (V[3 * f] == kNone || inf_face(f)) continue;
    const std::uint32_t g = N[3 * f + i];
    if (inf_face(g)) continue;  // a hull edge
    const int j = neighbour_index(g, f);
    const std::uint32_t a = V[3 * f + i], b = V[3 * f + ccw(i)], c = V[3 * f + cw(i)], d = V[3 * g + j];
    if (!(power_test_perturbed(P[a], W[a], P[b], W[b], P[c], W[c], P[d], W[d]) < 0)) continue;
    if (P[a] == P[d]) return false;
    // The quad a, b, d, c must be convex for the flip b-c -> a-d.
    if (orientation(P[a], P[b], P[d]) <= 0 || orientation(P[a], P[d], P[c]) <= 0) return false;
    if (++flips > max_flips) return false;
    // f = (a, b, c), g = (d, c, b) up to rotation. Outer neighbours:
    const std::uint32_t nf_b = N[3 * f + ccw(i)];  // across (c, a)
    const std::uint32_t nf_c = N[3 * f + cw(i)];   // across (a, b)
    const std::uint32_t ng_c = N[3 * g + ccw(j)];  // g's vertex after d is c: across (b, d)
    const std::uint32_t ng_b = N[3 * g + cw(j)];   // across (d, c)
    // New f = (a, b, d): across (b, d) ng_c, across (d, a) g, across (a, b) nf_c.
    V[3 * f] = a, V[3 * f + 1] = b, V[3 * f + 2] = d;
    N[3 * f] = ng_c, N[3 * f + 1] = g, N[3 * f + 2] = nf_c;
    // New g = (a, d, c): across (d, c) ng_b, across (c, a) nf_b, across (a, d) f.
    V[3 * g] = a, V[3 * g + 1] = d, V[3 * g + 2] = c;
    N[3 * g] = ng_b, N[3 * g + 1] = nf_b, N[3 * g + 2] = f;
    N[3 * ng_c + neighbour_index(ng_c, g)] = f;
    N[3 * nf_b + neighbour_index(nf_b, f)] = g;
    vface[a] = f, vface[b] = f, vface[d] = g, vface[c] = g;
    // The quad's four sides may have stopped being regular.
    stack.push_back(3 * f), stack.push_back(3 * f + 2), stack.push_back(3 * g), stack.push_back(3 * g + 1);
  }
  return true;
}

bool DynamicRegular::Impl::move_to(std::span<const Vec2> p, std::span<const double> w) {
  assert(p.size() == n && w.size() == n);
  P.assign(p.begin(), p.end());
  W.assign(w.begin(), w.end());
  // The spatial order (insertion batches, rebuilds) stays that of the old
  // positions: near enough for small moves, and only a matter of speed.
  begin_rebuild();              // every face may change: the log lists none
  const bool keep = two_d && hidden_list.empty() && !has_dups && flip_to_regular();
  has_dups = false, dups_known = false, dup_found = false;  // decided again, lazily
  if (!keep) {
    if (asked > 0) rebuild_from_asked();
    return false;
  }
  return true;
}

bool DynamicRegular::move(std::span<const Vec2> points, std::span<const double> weights) {
  if (points.size() != impl_->n || weights.size() != impl_->n) return false;
  return impl_->move_to(points, weights);
}

}  // namespace rtm
