// Connectivity of triangle lists (core/topology.h): the edge table, boundary
// loops, the manifold check and its repair.
#include "rt_mesh/core/topology.h"

#include <algorithm>
#include <numeric>
#include <queue>
#include <string>
#include <unordered_map>

namespace rtm {

EdgeTable::EdgeTable(std::span<const Tri> triangles) {
  const std::size_t n_sides = 3 * triangles.size();
  std::vector<std::pair<EdgeKey, std::uint32_t>> all(n_sides);
  for (std::size_t f = 0; f < triangles.size(); ++f)
    for (int k = 0; k < 3; ++k)
      all[3 * f + std::size_t(k)] = {edge_key(triangles[f][std::size_t(k)], triangles[f][std::size_t((k + 1) % 3)]),
                                     std::uint32_t(3 * f + std::size_t(k))};
  std::sort(all.begin(), all.end());
  keys_.reserve(n_sides / 2 + 1);
  offsets_.reserve(n_sides / 2 + 2);
  sides_.resize(n_sides);
  side_edge_.resize(n_sides);
  for (std::size_t i = 0; i < n_sides; ++i) {
    if (i == 0 || all[i].first != all[i - 1].first) {
      keys_.push_back(all[i].first);
      offsets_.push_back(std::uint32_t(i));
    }
    sides_[i] = all[i].second;
    side_edge_[all[i].second] = std::uint32_t(keys_.size() - 1);
  }
  offsets_.push_back(std::uint32_t(n_sides));
}

std::uint32_t EdgeTable::find(std::uint32_t a, std::uint32_t b) const {
  const EdgeKey k = edge_key(a, b);
  const auto it = std::lower_bound(keys_.begin(), keys_.end(), k);
  return it != keys_.end() && *it == k ? std::uint32_t(it - keys_.begin()) : npos;
}

std::uint32_t EdgeTable::face_with_side(std::span<const Tri> triangles, std::uint32_t a, std::uint32_t b) const {
  const std::uint32_t e = find(a, b);
  if (e == npos) return npos;
  for (std::uint32_t s : sides(e)) {
    const Tri& t = triangles[s / 3];
    if (t[s % 3] == a && t[(s % 3 + 1) % 3] == b) return s / 3;
  }
  return npos;
}

std::array<std::uint32_t, 3> EdgeTable::face_neighbours(std::uint32_t face) const {
  std::array<std::uint32_t, 3> out{npos, npos, npos};
  for (int k = 0; k < 3; ++k) {
    const auto s = sides(side_edge(face, k));
    if (s.size() == 2) out[std::size_t(k)] = (s[0] / 3 == face ? s[1] : s[0]) / 3;
  }
  return out;
}

namespace {

/// The directed edge of side id s.
std::pair<std::uint32_t, std::uint32_t> side_vertices(std::span<const Tri> triangles, std::uint32_t s) {
  const Tri& t = triangles[s / 3];
  return {t[s % 3], t[(s % 3 + 1) % 3]};
}

/// The fans of faces around vertex v: fan id (a root index into `faces`) of
/// every face in `faces` (the faces incident to v). Two faces are in one fan
/// when they share an edge (v, x) that `links(x, count)` accepts, `count`
/// being how many of v's faces hold that edge.
template <class Links>
std::vector<std::uint32_t> fans_around(const Mesh& mesh, std::uint32_t v, const std::vector<std::uint32_t>& faces,
                                       Links&& links) {
  std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> by_other;
  for (std::uint32_t i = 0; i < faces.size(); ++i)
    for (std::uint32_t x : mesh.triangles[faces[i]])
      if (x != v) by_other[x].push_back(i);
  std::vector<std::uint32_t> parent(faces.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (const auto& [x, list] : by_other)
    if (links(x, list.size()))
      for (std::size_t k = 1; k < list.size(); ++k) parent[find(list[k])] = find(list[0]);
  std::vector<std::uint32_t> root(faces.size());
  for (std::uint32_t i = 0; i < faces.size(); ++i) root[i] = find(i);
  return root;
}

std::vector<std::vector<std::uint32_t>> incident_faces(const Mesh& mesh) {
  std::vector<std::vector<std::uint32_t>> incident(mesh.positions.size());
  for (std::uint32_t f = 0; f < mesh.triangles.size(); ++f)
    for (std::uint32_t v : mesh.triangles[f]) incident[v].push_back(f);
  return incident;
}

}  // namespace

std::vector<std::vector<std::uint32_t>> chain_edges(std::span<const std::pair<std::uint32_t, std::uint32_t>> directed) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> e(directed.begin(), directed.end());
  std::sort(e.begin(), e.end());
  std::vector<std::uint8_t> used(e.size(), 0);
  auto next_out = [&](std::uint32_t v) -> std::size_t {
    auto it = std::lower_bound(e.begin(), e.end(), std::pair{v, 0u});
    for (std::size_t k = std::size_t(it - e.begin()); k < e.size() && e[k].first == v; ++k)
      if (!used[k]) return k;
    return SIZE_MAX;
  };
  std::vector<std::vector<std::uint32_t>> loops;
  for (std::size_t s = 0; s < e.size(); ++s) {
    if (used[s]) continue;
    std::vector<std::uint32_t> loop{e[s].first};
    for (std::size_t k = s; k != SIZE_MAX;) {
      used[k] = 1;
      const std::uint32_t to = e[k].second;
      if (to == loop.front()) break;  // closed
      loop.push_back(to);
      k = next_out(to);
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

std::vector<std::vector<std::uint32_t>> boundary_loops(std::span<const Tri> triangles, const EdgeTable& edges) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> directed;
  for (std::uint32_t e = 0; e < edges.edge_count(); ++e)
    if (edges.face_count(e) == 1) directed.push_back(side_vertices(triangles, edges.sides(e)[0]));
  return chain_edges(directed);
}

std::vector<std::uint32_t> evenly_spaced(std::span<const std::uint32_t> loop, std::size_t count) {
  std::vector<std::uint32_t> out;
  for (std::size_t k = 0; k < count && !loop.empty(); ++k) out.push_back(loop[loop.size() * k / count]);
  return out;
}

Result<std::vector<std::uint32_t>> disk_boundary_loop(const Mesh& mesh) {
  const std::size_t n = mesh.positions.size();
  for (std::uint32_t f = 0; f < mesh.triangles.size(); ++f)
    for (std::uint32_t v : mesh.triangles[f])
      if (v >= n) return make_error("triangles[" + std::to_string(f) + "]: index out of range");
  const EdgeTable edges(mesh.triangles);
  for (std::uint32_t e = 0; e < edges.edge_count(); ++e) {
    const auto s = edges.sides(e);
    if (s.size() > 2 || (s.size() == 2 && side_vertices(mesh.triangles, s[0]) == side_vertices(mesh.triangles, s[1]))) {
      const auto [a, b] = side_vertices(mesh.triangles, s[s.size() - 1]);
      return make_error("edge (" + std::to_string(a) + "," + std::to_string(b) +
                        "): not manifold or inconsistently oriented");
    }
  }
  auto loops = boundary_loops(mesh.triangles, edges);
  std::size_t boundary_edges = 0;
  for (const auto& l : loops) boundary_edges += l.size();
  if (boundary_edges < 3) return make_error("mesh: not a disk (no boundary loop)");
  if (loops.size() != 1) return make_error("mesh: not a disk (more than one boundary loop)");
  std::vector<std::uint32_t> sorted = loops.front();
  std::sort(sorted.begin(), sorted.end());
  if (const auto twice = std::adjacent_find(sorted.begin(), sorted.end()); twice != sorted.end())
    return make_error("vertex " + std::to_string(*twice) + ": boundary not manifold");
  return std::move(loops.front());
}

long long euler_characteristic(std::span<const Tri> triangles, const EdgeTable& edges) {
  std::vector<std::uint32_t> vs;
  vs.reserve(3 * triangles.size());
  for (const Tri& t : triangles) vs.insert(vs.end(), t.begin(), t.end());
  std::sort(vs.begin(), vs.end());
  const auto used = std::unique(vs.begin(), vs.end()) - vs.begin();
  return (long long)used - (long long)edges.edge_count() + (long long)triangles.size();
}

Status check_manifold(const Mesh& mesh, bool allow_pinched_vertices) {
  const std::size_t n = mesh.positions.size();
  const std::size_t F = mesh.triangles.size();
  // The earliest face with the same vertex set, for every later one.
  std::vector<std::uint32_t> duplicate_of(F, UINT32_MAX);
  {
    std::vector<std::pair<Tri, std::uint32_t>> sorted(F);
    for (std::uint32_t f = 0; f < F; ++f) {
      Tri s = mesh.triangles[f];
      std::sort(s.begin(), s.end());
      sorted[f] = {s, f};
    }
    std::sort(sorted.begin(), sorted.end());
    for (std::size_t i = 1; i < F; ++i)
      if (sorted[i].first == sorted[i - 1].first)
        duplicate_of[sorted[i].second] =
            duplicate_of[sorted[i - 1].second] == UINT32_MAX ? sorted[i - 1].second : duplicate_of[sorted[i - 1].second];
  }
  const EdgeTable edges(mesh.triangles);
  // Faces in order, each checked against the faces before it: the first
  // problem found is the one named.
  for (std::uint32_t f = 0; f < F; ++f) {
    const Tri& t = mesh.triangles[f];
    for (std::uint32_t v : t)
      if (v >= n) return make_error("faces[" + std::to_string(f) + "]: vertex " + std::to_string(v) + " out of range");
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
      return make_error("faces[" + std::to_string(f) + "]: repeated vertex (degenerate face)");
    if (duplicate_of[f] != UINT32_MAX)
      return make_error("faces[" + std::to_string(f) + "]: duplicate of faces[" + std::to_string(duplicate_of[f]) + "]");
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[std::size_t(k)], b = t[std::size_t((k + 1) % 3)];
      const std::uint32_t side = 3 * f + std::uint32_t(k);
      const auto sides = edges.sides(edges.side_edge(f, k));
      const std::size_t earlier = std::size_t(std::find(sides.begin(), sides.end(), side) - sides.begin());
      if (earlier >= 2)
        return make_error("edge (" + std::to_string(std::min(a, b)) + "," + std::to_string(std::max(a, b)) +
                          "): shared by more than two faces (non-manifold)");
      for (std::size_t i = 0; i < earlier; ++i)
        if (side_vertices(mesh.triangles, sides[i]) == std::pair{a, b})
          return make_error("edge (" + std::to_string(a) + "," + std::to_string(b) + "): faces " +
                            std::to_string(sides[i] / 3) + " and " + std::to_string(f) +
                            " are inconsistently oriented");
    }
  }
  if (allow_pinched_vertices) return {};
  // Vertex fans: incident faces connected through edges at the vertex.
  const auto incident = incident_faces(mesh);
  for (std::uint32_t v = 0; v < n; ++v) {
    const auto& fs = incident[v];
    if (fs.size() < 2) continue;
    const std::vector<std::uint32_t> root = fans_around(mesh, v, fs, [](std::uint32_t, std::size_t) { return true; });
    std::size_t fans = 0;
    for (std::uint32_t i = 0; i < fs.size(); ++i) fans += root[i] == i;
    if (fans > 1)
      return make_error("vertex " + std::to_string(v) + ": not manifold (" + std::to_string(fans) +
                        " separate fans of faces meet there)");
  }
  return {};
}

Result<Repaired> repair_manifold(const Mesh& input) {
  Repaired r;
  r.mesh.positions = input.positions;
  r.source.resize(input.positions.size());
  std::iota(r.source.begin(), r.source.end(), 0u);
  {
    std::vector<std::pair<Tri, std::uint32_t>> sorted;
    for (std::uint32_t f = 0; f < input.triangles.size(); ++f) {
      const Tri& t = input.triangles[f];
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
      Tri s = t;
      std::sort(s.begin(), s.end());
      sorted.push_back({s, f});
    }
    std::sort(sorted.begin(), sorted.end());
    std::vector<std::uint8_t> keep(input.triangles.size(), 0);
    for (std::size_t i = 0; i < sorted.size(); ++i)
      if (i == 0 || sorted[i].first != sorted[i - 1].first) keep[sorted[i].second] = 1;
    for (std::uint32_t f = 0; f < input.triangles.size(); ++f) {
      if (keep[f]) r.mesh.triangles.push_back(input.triangles[f]), r.face_source.push_back(f);
      else ++r.dropped_faces;
    }
  }
  Mesh& m = r.mesh;
  const std::size_t F = m.triangles.size();
  const EdgeTable edges(m.triangles);
  // Orient consistently by BFS over edges with exactly two faces; links that
  // cannot be oriented (non-orientable pieces) are cut.
  std::vector<int> flip(F, -1);
  std::vector<std::uint8_t> cut(edges.edge_count(), 0);
  auto has_directed = [&](std::uint32_t f, std::uint32_t a, std::uint32_t b) {
    const Tri& t = m.triangles[f];
    const bool flipped = flip[f] == 1;
    for (int e = 0; e < 3; ++e) {
      std::uint32_t x = t[std::size_t(e)], y = t[std::size_t((e + 1) % 3)];
      if (flipped) std::swap(x, y);
      if (x == a && y == b) return true;
    }
    return false;
  };
  for (std::uint32_t s = 0; s < F; ++s) {
    if (flip[s] != -1) continue;
    flip[s] = 0;
    std::queue<std::uint32_t> q;
    q.push(s);
    while (!q.empty()) {
      const std::uint32_t f = q.front();
      q.pop();
      const Tri& t = m.triangles[f];
      for (int k = 0; k < 3; ++k) {
        std::uint32_t a = t[std::size_t(k)], b = t[std::size_t((k + 1) % 3)];
        if (flip[f] == 1) std::swap(a, b);
        const std::uint32_t e = edges.side_edge(f, k);
        const auto sides = edges.sides(e);
        if (sides.size() != 2) continue;
        const std::uint32_t g = sides[0] / 3 == f ? sides[1] / 3 : sides[0] / 3;
        if (flip[g] == -1) {
          flip[g] = 0;
          if (has_directed(g, a, b)) flip[g] = 1;  // g must hold b->a
          q.push(g);
        } else if (has_directed(g, a, b)) {
          cut[e] = 1;
        }
      }
    }
  }
  for (std::uint32_t f = 0; f < F; ++f)
    if (flip[f] == 1) std::swap(m.triangles[f][1], m.triangles[f][2]), ++r.flipped_faces;
  // Split vertices into fans: faces around v linked across manifold, uncut edges (v,x).
  const std::size_t n = m.positions.size();
  const auto incident = incident_faces(m);
  for (std::uint32_t v = 0; v < n; ++v) {
    const auto& fs = incident[v];
    if (fs.size() < 2) continue;
    const std::vector<std::uint32_t> fan = fans_around(m, v, fs, [&](std::uint32_t x, std::size_t count) {
      // Ids split off at earlier vertices are not in the table: never cut.
      const std::uint32_t e = edges.find(v, x);
      return count == 2 && (e == EdgeTable::npos || !cut[e]);
    });
    std::unordered_map<std::uint32_t, std::uint32_t> copy_of_root;
    for (std::uint32_t i = 0; i < fs.size(); ++i) {
      const std::uint32_t root = fan[i];
      if (copy_of_root.empty()) copy_of_root[root] = v;
      auto it = copy_of_root.find(root);
      if (it == copy_of_root.end()) {
        const std::uint32_t nv = std::uint32_t(m.positions.size());
        m.positions.push_back(m.positions[v]);
        r.source.push_back(r.source[v]);
        ++r.split_vertices;
        it = copy_of_root.emplace(root, nv).first;
      }
      if (it->second != v)
        for (std::uint32_t& x : m.triangles[fs[i]])
          if (x == v) x = it->second;
    }
  }
  if (auto s = check_manifold(m); !s) return make_error("repair left the mesh non-manifold: " + s.error().message);
  return r;
}

}  // namespace rtm
