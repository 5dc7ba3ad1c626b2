// Charts: region growing from seeds, disk checks and splitting (paper §IV; §V.A.1 "charts are created by a region growing
// algorithm using control points as seeds").
#include "rt_mesh/bake/charts.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <queue>
#include <string>
#include <unordered_map>

namespace rtm {
namespace {

Vec3 centroid(const Mesh& m, const Tri& t) {
  const Vec3 a = m.positions[t[0]], b = m.positions[t[1]], c = m.positions[t[2]];
  return {(a.x + b.x + c.x) / 3, (a.y + b.y + c.y) / 3, (a.z + b.z + c.z) / 3};
}

std::vector<Vec3> centroids(const Mesh& mesh) {
  std::vector<Vec3> c(mesh.triangles.size());
  for (std::size_t f = 0; f < c.size(); ++f) c[f] = centroid(mesh, mesh.triangles[f]);
  return c;
}

/// Faces adjacent across edges shared by exactly two faces, less the sides
/// in `cut` (3 per face, or empty).
std::vector<std::array<std::uint32_t, 3>> face_adjacency(const Mesh& mesh, std::span<const std::uint8_t> cut = {}) {
  const EdgeTable edges(mesh.triangles);
  std::vector<std::array<std::uint32_t, 3>> adj(mesh.triangles.size());
  for (std::uint32_t f = 0; f < mesh.triangles.size(); ++f) {
    adj[f] = edges.face_neighbours(f);
    if (cut.size() == 3 * mesh.triangles.size())
      for (std::size_t k = 0; k < 3; ++k)
        if (cut[3 * std::size_t(f) + k]) adj[f][k] = UINT32_MAX;
  }
  return adj;
}

/// Multi-source Dijkstra over face centroids restricted to faces with
/// `allowed(face)`; label[face] = index of the nearest seed.
void grow(const std::vector<std::array<std::uint32_t, 3>>& adj, const std::vector<Vec3>& cen,
          const std::vector<std::uint32_t>& seeds, const std::function<bool(std::uint32_t)>& allowed,
          std::vector<double>& d, std::vector<std::uint32_t>& label, std::uint32_t first_label) {
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  for (std::size_t s = 0; s < seeds.size(); ++s) {
    d[seeds[s]] = 0, label[seeds[s]] = first_label + std::uint32_t(s);
    q.push({0.0, seeds[s]});
  }
  while (!q.empty()) {
    auto [df, f] = q.top();
    q.pop();
    if (df > d[f]) continue;
    for (std::uint32_t g : adj[f]) {
      if (g == UINT32_MAX || !allowed(g)) continue;
      const double nd = df + distance(cen[f], cen[g]);
      if (nd < d[g]) d[g] = nd, label[g] = label[f], q.push({nd, g});
    }
  }
}

}  // namespace

ChartMesh extract_chart(const Mesh& mesh, const Charting& charting, std::uint32_t chart) {
  std::vector<std::uint32_t> faces;
  for (std::uint32_t f = 0; f < mesh.triangles.size(); ++f)
    if (charting.face_chart[f] == chart) faces.push_back(f);
  return extract_faces(mesh, faces);
}

ChartMesh extract_faces(const Mesh& mesh, std::span<const std::uint32_t> faces) {
  ChartMesh c;
  std::unordered_map<std::uint32_t, std::uint32_t> local;
  local.reserve(faces.size());
  for (std::uint32_t f : faces) {
    Tri t{};
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t g = mesh.triangles[f][k];
      auto [it, fresh] = local.emplace(g, std::uint32_t(c.global.size()));
      if (fresh) c.global.push_back(g), c.mesh.positions.push_back(mesh.positions[g]);
      t[k] = it->second;
    }
    c.mesh.triangles.push_back(t);
    c.faces.push_back(f);
  }
  return c;
}

std::string chart_disk_problem(const ChartMesh& chart) {
  const Mesh& m = chart.mesh;
  if (m.triangles.empty()) return "empty chart";
  if (auto s = check_manifold(m); !s) return s.error().message;
  const EdgeTable edges(m.triangles);
  std::size_t boundary = 0;
  for (std::uint32_t e = 0; e < edges.edge_count(); ++e) boundary += edges.face_count(e) == 1;
  const long euler = long(m.positions.size()) - long(edges.edge_count()) + long(m.triangles.size());
  if (boundary < 3) return "no boundary (a closed piece)";
  if (euler != 1) return "Euler characteristic " + std::to_string(euler) + " (not a disk)";
  if (boundary_loops(m.triangles, edges).size() != 1) return "more than one boundary loop";
  return {};
}

namespace {

/// Region growing inside one chart, with scratch arrays sized to the mesh
/// allocated once and reset only on the chart's faces.
struct Splitter {
  const Mesh& mesh;
  std::vector<std::array<std::uint32_t, 3>> adj;
  std::vector<std::array<std::uint32_t, 3>> full_adj;  ///< without the cuts (only when there are cuts)
  std::vector<Vec3> cen;
  Charting& charting;
  std::vector<std::vector<std::uint32_t>> faces_of;
  std::vector<double> d;
  std::vector<std::uint32_t> label;

  Splitter(const Mesh& m, Charting& c, std::span<const std::uint8_t> cut = {})
      : mesh(m), adj(face_adjacency(m, cut)), cen(centroids(m)), charting(c), faces_of(c.count),
        d(m.triangles.size(), std::numeric_limits<double>::infinity()), label(m.triangles.size(), UINT32_MAX) {
    if (cut.size() == 3 * m.triangles.size()) full_adj = face_adjacency(m);
    for (std::uint32_t f = 0; f < m.triangles.size(); ++f) faces_of[c.face_chart[f]].push_back(f);
  }

  /// A cut side whose two faces are both in chart c (the chart touches
  /// itself across a seam), as "faces[f]: ...", or empty.
  std::string seam_inside(std::uint32_t c) const {
    if (full_adj.empty()) return {};
    for (std::uint32_t f : faces_of[c])
      for (std::size_t k = 0; k < 3; ++k)
        if (adj[f][k] == UINT32_MAX && full_adj[f][k] != UINT32_MAX && charting.face_chart[full_adj[f][k]] == c)
          return "a seam edge of face " + std::to_string(f) + " lies inside the chart";
    return {};
  }

  void split(std::uint32_t chart) {
    const std::vector<std::uint32_t> faces = faces_of[chart];
    if (faces.size() < 2) return;
    auto in_chart = [&](std::uint32_t f) { return charting.face_chart[f] == chart; };
    const double inf = std::numeric_limits<double>::infinity();
    auto farthest_from = [&](std::uint32_t seed) {
      for (std::uint32_t f : faces) d[f] = inf;
      grow(adj, cen, {seed}, in_chart, d, label, 0);
      std::uint32_t best = seed;
      for (std::uint32_t f : faces)
        if (d[f] != inf && d[f] > d[best]) best = f;
      return best;
    };
    const std::uint32_t a = farthest_from(faces[0]);
    std::uint32_t b = farthest_from(a);
    if (b == a) b = faces[0] == a ? faces[1] : faces[0];
    for (std::uint32_t f : faces) d[f] = inf;
    grow(adj, cen, {a, b}, in_chart, d, label, 0);
    const std::uint32_t fresh = charting.count++;
    faces_of.emplace_back();
    faces_of[chart].clear();
    for (std::uint32_t f : faces) {
      if (label[f] == 1) charting.face_chart[f] = fresh;
      faces_of[charting.face_chart[f]].push_back(f);
    }
  }

  /// Merges adjacent charts while their union is a disk (no seam inside) of
  /// at most `cap` faces, smallest chart first, its longest shared border
  /// first; then renumbers the charts in their old order. Splitting a chart
  /// until its pieces are disks leaves slivers where a mesh has handles and
  /// long fan triangles (a genus-10 CAD part: 161 charts for 11k faces), and
  /// every vertex in three charts is a corner that every LOD level keeps.
  void merge(std::size_t cap) {
    for (bool any = true; any;) {
      any = false;
      // Chart pairs across uncut edges that could merge (each edge once: from its face in the smaller chart id).
      std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
      for (std::uint32_t f = 0; f < mesh.triangles.size(); ++f)
        for (std::uint32_t g : adj[f]) {
          if (g == UINT32_MAX) continue;
          const std::uint32_t ca = charting.face_chart[f], cb = charting.face_chart[g];
          if (ca < cb && faces_of[ca].size() + faces_of[cb].size() <= cap) pairs.push_back({ca, cb});
        }
      if (pairs.empty()) break;
      std::sort(pairs.begin(), pairs.end());
      std::vector<std::pair<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t>> shared;
      for (std::size_t i = 0; i < pairs.size();) {
        std::size_t j = i;
        while (j < pairs.size() && pairs[j] == pairs[i]) ++j;
        shared.push_back({pairs[i], std::uint32_t(j - i)});
        i = j;
      }
      std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> next(charting.count);  // (shared, chart)
      for (const auto& [ab, n] : shared) next[ab.first].push_back({n, ab.second}), next[ab.second].push_back({n, ab.first});
      std::vector<std::uint32_t> order(charting.count);
      std::iota(order.begin(), order.end(), 0u);
      std::stable_sort(order.begin(), order.end(),
                       [&](std::uint32_t x, std::uint32_t y) { return faces_of[x].size() < faces_of[y].size(); });
      std::vector<std::uint8_t> touched(charting.count, 0);
      for (const std::uint32_t c : order) {
        if (touched[c] || faces_of[c].empty()) continue;
        auto& cand = next[c];
        std::stable_sort(cand.begin(), cand.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
        for (const auto& [n_shared, o] : cand) {
          if (touched[o] || faces_of[c].size() + faces_of[o].size() > cap) continue;
          const std::size_t keep = faces_of[c].size();
          for (std::uint32_t f : faces_of[o]) charting.face_chart[f] = c, faces_of[c].push_back(f);
          if (chart_disk_problem(extract_faces(mesh, faces_of[c])).empty() && seam_inside(c).empty()) {
            faces_of[o].clear();
            touched[c] = touched[o] = 1, any = true;
            break;
          }
          faces_of[c].resize(keep);
          for (std::uint32_t f : faces_of[o]) charting.face_chart[f] = o;
        }
      }
    }
    std::vector<std::uint32_t> id(charting.count, UINT32_MAX);
    std::uint32_t count = 0;
    for (std::uint32_t c = 0; c < charting.count; ++c)
      if (!faces_of[c].empty()) id[c] = count++;
    for (std::uint32_t& c : charting.face_chart) c = id[c];
    std::vector<std::vector<std::uint32_t>> kept(count);
    for (std::uint32_t c = 0; c < charting.count; ++c)
      if (id[c] != UINT32_MAX) kept[id[c]] = std::move(faces_of[c]);
    faces_of = std::move(kept);
    charting.count = count;
  }

  /// Splits `chart` until it and every piece split off are disks; returns
  /// the new chart ids.
  Result<std::vector<std::uint32_t>> make_disk(std::uint32_t chart, bool split_first) {
    std::vector<std::uint32_t> fresh;
    std::vector<std::uint32_t> todo{chart};
    bool force = split_first;
    while (!todo.empty()) {
      const std::uint32_t c = todo.back();
      todo.pop_back();
      for (int guard = 0;; ++guard) {
        const ChartMesh cm = extract_faces(mesh, faces_of[c]);
        std::string why = force ? std::string("split requested") : chart_disk_problem(cm);
        if (why.empty()) why = seam_inside(c);
        force = false;
        if (why.empty()) break;
        if (cm.faces.size() < 2 || guard == 64)
          return make_error("faces[" + std::to_string(cm.faces.empty() ? 0 : cm.faces[0]) +
                            "]: cannot form a disk chart: " + why);
        split(c);
        fresh.push_back(charting.count - 1);
        todo.push_back(charting.count - 1);
      }
    }
    return fresh;
  }
};

}  // namespace

Result<std::vector<std::uint32_t>> split_chart(const Mesh& mesh, Charting& charting, std::uint32_t chart) {
  Splitter splitter(mesh, charting);
  return splitter.make_disk(chart, true);
}

Result<Charting> grow_charts(const Mesh& mesh, const ChartOptions& options) {
  const std::size_t F = mesh.triangles.size();
  if (F == 0) return make_error("mesh: no faces");
  if (!options.cut_sides.empty() && options.cut_sides.size() != 3 * F)
    return make_error("mesh: " + std::to_string(options.cut_sides.size()) + " cut sides for " + std::to_string(F) +
                      " faces (3 per face)");
  const auto adj = face_adjacency(mesh, options.cut_sides);
  const auto cen = centroids(mesh);
  const double inf = std::numeric_limits<double>::infinity();

  // Connected components of the face graph: each needs at least one seed.
  std::vector<std::uint32_t> comp(F, UINT32_MAX);
  std::vector<std::uint32_t> comp_first;
  for (std::uint32_t s = 0; s < F; ++s) {
    if (comp[s] != UINT32_MAX) continue;
    const std::uint32_t c = std::uint32_t(comp_first.size());
    comp_first.push_back(s);
    std::queue<std::uint32_t> q;
    q.push(s), comp[s] = c;
    while (!q.empty()) {
      const std::uint32_t f = q.front();
      q.pop();
      for (std::uint32_t g : adj[f])
        if (g != UINT32_MAX && comp[g] == UINT32_MAX) comp[g] = c, q.push(g);
    }
  }

  std::vector<std::uint32_t> seeds;
  std::vector<bool> comp_seeded(comp_first.size(), false);
  for (const Vec3& p : options.seeds) {
    std::uint32_t best = 0;
    double bd = inf;
    for (std::uint32_t f = 0; f < F; ++f)
      if (const double dd = distance(cen[f], p); dd < bd) bd = dd, best = f;
    if (const auto it = std::find(seeds.begin(), seeds.end(), best); it != seeds.end()) {
      if (options.exact_seeds)
        return make_error("seed " + std::to_string(seeds.size()) + ": nearest face " + std::to_string(best) +
                          " is also the face of seed " + std::to_string(it - seeds.begin()));
    } else {
      seeds.push_back(best);
    }
    comp_seeded[comp[best]] = true;
  }
  for (std::size_t c = 0; c < comp_first.size(); ++c) {
    if (comp_seeded[c]) continue;
    if (options.exact_seeds)
      return make_error("face " + std::to_string(comp_first[c]) + ": its connected component has no seed");
    seeds.push_back(comp_first[c]);
  }

  const std::size_t wanted = std::max<std::size_t>(
      seeds.size(), options.charts ? options.charts
                                   : (F + std::max<std::uint32_t>(options.target_faces, 1) - 1) /
                                         std::max<std::uint32_t>(options.target_faces, 1));
  std::vector<double> d(F, inf);
  std::vector<std::uint32_t> label(F, UINT32_MAX);
  auto all = [](std::uint32_t) { return true; };
  grow(adj, cen, seeds, all, d, label, 0);
  // Farthest-point seeding: each new seed is the face farthest from all
  // seeds so far; growing from it only relabels faces that it is nearer to.
  while (options.seeds.empty() && seeds.size() < wanted) {
    std::uint32_t far = 0;
    for (std::uint32_t f = 1; f < F; ++f)
      if (d[f] > d[far]) far = f;
    if (d[far] <= 0) break;
    seeds.push_back(far);
    grow(adj, cen, {far}, all, d, label, std::uint32_t(seeds.size() - 1));
  }
  Charting charting;
  charting.face_chart = label;
  charting.count = std::uint32_t(seeds.size());
  // Make every chart a disk: split the ones that are not, until they are.
  Splitter splitter(mesh, charting, options.cut_sides);
  if (options.exact_seeds) {
    for (std::uint32_t c = 0; c < charting.count; ++c)
      if (std::string why = chart_disk_problem(extract_chart(mesh, charting, c)); !why.empty() ||
          !(why = splitter.seam_inside(c)).empty())
        return make_error("chart " + std::to_string(c) + " (grown from seed " + std::to_string(c) +
                          "): not a disk: " + why);
    return charting;
  }
  const std::uint32_t grown = charting.count;
  for (std::uint32_t c = 0; c < grown; ++c) {
    auto fresh = splitter.make_disk(c, false);
    if (!fresh) return fresh.error();
  }
  if (options.merge && options.seeds.empty() && options.charts == 0) splitter.merge(std::max<std::uint32_t>(options.target_faces, 1));
  return charting;
}

}  // namespace rtm
