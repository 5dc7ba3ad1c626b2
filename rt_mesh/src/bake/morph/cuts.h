// Internal to the bake part: cutting closed meshes open along loops, shared
// by the handle layouts (morph/handles.cpp: genus 1; morph/genus.cpp: genus 2
// and above). Defined in morph/handles.cpp.
#pragma once

#include <cstdint>
#include <unordered_set>
#include <vector>

#include "tracer.h"

namespace rtm::morph_detail {

/// Vertex adjacency (sorted, unique neighbours).
struct Graph {
  std::vector<std::vector<std::uint32_t>> nb;
  explicit Graph(const Mesh& m);
};

/// Dijkstra over edge lengths from `from`; vertices with blocked[v] are not
/// entered (except `allow`, where paths end). `penalty` (optional) is added
/// to the cost of entering a vertex.
void dijkstra(const Mesh& m, const Graph& g, std::uint32_t from, const std::vector<std::uint8_t>* blocked,
              std::uint32_t allow, std::vector<double>& dist, std::vector<std::uint32_t>& prev,
              const std::vector<double>* penalty = nullptr);

/// The mesh cut open along `cut` (undirected edge keys): a vertex gets one
/// copy per fan of faces between cut edges around it. `original[v]` is the
/// vertex a copy came from. Requires every edge in exactly two faces.
struct Cut {
  Mesh mesh;
  std::vector<std::uint32_t> original;
};
Cut cut_along(const Mesh& m, const std::unordered_set<EdgeKey>& cut);

std::unordered_set<EdgeKey> cycle_edges(const std::vector<std::uint32_t>& c, bool closed);
double cycle_length(const Mesh& m, const std::vector<std::uint32_t>& c);

/// The shortest loop of the greedy homotopy basis at `base` (Erickson and
/// Whittlesey 2005), as a simple cycle; empty when the surface has no handle.
/// With `penalty`, loops through penalised vertices count as that much longer.
std::vector<std::uint32_t> shortest_basis_loop(const Mesh& m, const Graph& g, const EdgeTable& edges,
                                               std::uint32_t base, const std::vector<double>* penalty = nullptr);

/// In a mesh `c` cut open along loop `M` (of the uncut mesh; `copies`: per
/// uncut vertex its copies in c), the shortest path between the two copies of
/// one vertex of M (up to 16 tried, evenly along M) over vertices not
/// `blocked`: c's vertices from copy 1 back to copy 0, and M's position.
struct Crossing {
  std::vector<std::uint32_t> path;
  std::size_t at = 0;
};
Crossing shortest_crossing(const Cut& c, const Graph& g, const std::vector<std::uint32_t>& M,
                           const std::vector<std::vector<std::uint32_t>>& copies, const std::vector<std::uint8_t>& blocked);

/// Up to `count` base points far apart (farthest-point sampling from vertex
/// `first` over the graph distance); vertices with a penalty are skipped.
std::vector<std::uint32_t> far_apart_bases(const Mesh& m, const Graph& g, std::uint32_t first, int count,
                                           const std::vector<double>* penalty = nullptr);

}  // namespace rtm::morph_detail
