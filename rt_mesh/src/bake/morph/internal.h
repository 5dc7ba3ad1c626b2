// Internal to the bake part: the morph bake's two sides (source and
// destination) of the common chart graph, shared by morph/sides.cpp (charts,
// corners, the parameterization of each chart pair), morph/morph_bake.cpp (vertex
// correspondence, assembly, verification) and morph/align.cpp (the
// mass-spring relaxation).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "rt_mesh/bake/charts.h"
#include "rt_mesh/bake/parameterize.h"
#include "rt_mesh/bake/morph/morph_bake.h"

namespace rtm::morph_detail {

inline constexpr std::uint32_t kNone = UINT32_MAX;

inline std::string str(std::size_t v) { return std::to_string(v); }

// One side (source or destination) of the chart graph.

struct SideChart {
  std::vector<std::uint32_t> global;     // local -> side vertex
  std::unordered_map<std::uint32_t, std::uint32_t> local;  // side vertex -> local
  Mesh mesh;                             // local positions / triangles
  std::vector<std::uint32_t> loop;       // local, counter-clockwise
  std::vector<std::uint32_t> label;      // per loop edge (loop[i], loop[i+1]): chart across it (K = outside)
  std::vector<std::size_t> corner_at;    // loop positions of corners; corner_at[0] matches the other side's
  std::vector<double> arc_fraction;      // per loop position: arc-length fraction within its arc
  std::vector<double> corner_fraction;   // per corner: loop-length fraction from corner 0
  std::vector<std::uint8_t> on_loop;     // per local vertex
  std::vector<float> uv, w;              // stored values (float32, verified)
  bool even_arcs = false;                // arc fractions with short edges lengthened (arc_fractions)
};

struct Side {
  const Mesh* mesh = nullptr;
  std::vector<SideChart> charts;
  std::vector<std::uint8_t> corner;  // per vertex
};


inline Vec2 uv_of(const SideChart& sc, std::uint32_t local) { return {sc.uv[2 * local], sc.uv[2 * local + 1]}; }

/// Region growing from the pairs (chart i from pair i), boundary loops and
/// their labels, corners where the label changes.
Status build_side(const Mesh& mesh, const std::vector<MorphPair>& pairs, bool source, Side& side);
/// The same from a given charting (every chart a disk).
Status build_side_from(const Mesh& mesh, const Charting& charting, bool source, Side& side);

/// A consistent patch layout (morph/layout.cpp): the same triangulation of
/// the K control points embedded in both meshes as vertex-disjoint edge
/// paths; its 2K - 4 faces are the charts, with the same ids on both sides.
/// A guide for the destination's curves (Tracer::set_guide): each follows
/// the source's path, mapped by `to_destination` (source frame ->
/// destination frame), with h a fraction of the destination's diagonal.
struct CurveGuide {
  Similarity to_destination;
  double h = 0.02, weight = 4.0;
};
struct TracedLayout {
  const CurveGuide* guide = nullptr;  // in: set before tracing, or none
  Charting source, destination;
  std::vector<std::array<std::uint32_t, 2>> curves;  // control-point indices
  std::size_t refined_source = 0, refined_destination = 0;  // vertices added where curves had no room
  // Control points the layout added (control indices K, K + 1, ...): a vertex on each mesh.
  std::vector<std::uint32_t> steiner_source, steiner_destination;
  std::vector<std::vector<std::uint32_t>> chart_curves;  // per chart: its three curve ids, sorted
};
/// Splits the ring edges of each control vertex (and the faces across them)
/// at their midpoints until its valence is at least `min_valence` (at most 4
/// passes), so that many curves can leave it with room between them. Returns
/// the vertices added; the surface is unchanged.
std::size_t refine_control_rings(Mesh& mesh, const std::vector<std::uint32_t>& control, std::size_t min_valence);
/// `cs`, `cd`: the control points' vertices on each mesh (closed, genus 0,
/// consistently oriented). Where a curve finds no room, edges between curves
/// are split (vertices appended to the mesh; the surface is unchanged) and it
/// is traced again. Fails with the reason when a curve still finds none.
/// `split_faces`: layout faces (by their curves, as in chart_curves of an
/// earlier trace with the same input) that get a Steiner point as well.
Result<TracedLayout> trace_layout(Mesh& source, Mesh& destination, const std::vector<std::uint32_t>& cs,
                                  const std::vector<std::uint32_t>& cd,
                                  const std::vector<std::vector<std::uint32_t>>& split_faces = {},
                                  const CurveGuide* guide = nullptr);
/// A layout given as a graph (genus above 0): curves between control points
/// in tracing order, and per control point its curves in counter-clockwise
/// order. trace_graph traces it on both meshes in that order; its `faces`
/// faces are the charts.
struct LayoutGraph {
  std::vector<std::array<std::uint32_t, 2>> curves;
  std::vector<std::vector<std::uint32_t>> order;
  std::size_t faces = 0;
};
/// `given_source`, `given_destination` (optional, per curve): paths taken as
/// they are instead of traced (checked against the cyclic order).
/// `split_faces`: faces (by their curves, as in chart_curves of an earlier
/// trace with the same input) that get a Steiner point after the graph's
/// curves, as in trace_layout; faces over trace_layout's size cap get one too.
Result<TracedLayout> trace_graph(Mesh& source, Mesh& destination, const std::vector<std::uint32_t>& cs,
                                 const std::vector<std::uint32_t>& cd, const LayoutGraph& graph,
                                 const std::vector<std::vector<std::uint32_t>>* given_source = nullptr,
                                 const std::vector<std::vector<std::uint32_t>>* given_destination = nullptr,
                                 const std::vector<std::vector<std::uint32_t>>& split_faces = {});
/// Genus 1 (morph/handles.cpp): the nu x nv torus grid with a diagonal per
/// cell (nu, nv >= 3), and on a mesh the vertices of that grid in periodic
/// coordinates from cutting it open along a meridian and a longitude.
LayoutGraph torus_grid_graph(std::uint32_t nu, std::uint32_t nv);
Result<std::vector<std::uint32_t>> torus_grid_points(const Mesh& mesh, std::uint32_t nu, std::uint32_t nv);
/// Genus 2 and above (morph/genus.cpp): both meshes cut open into one disk
/// along meridians, longitudes and connectors (the destination's handles
/// matched to the source's in `pose`), and the layout graph of one template
/// triangulation of that disk, glued; the control points on each mesh.
/// Edges between two cut vertices are split (vertices appended to the
/// meshes; the surfaces are unchanged).
struct GenusLayout {
  std::vector<std::uint32_t> source, destination;
  // Per curve: the curves on the cuts are given (the cut between their
  // points), not traced; empty for the others.
  std::vector<std::vector<std::uint32_t>> source_paths, destination_paths;
  LayoutGraph graph;
  std::size_t refined = 0;     // vertices added on both meshes
};
/// `variant` 0..7: the tracing order and the ring's place in the template.
inline constexpr int kGenusVariants = 8;
Result<GenusLayout> genus_layout(Mesh& source, Mesh& destination, std::size_t genus, const Similarity& pose,
                                 int variant);
/// Loop positions of the corners of a chart (label changes or marked corners).
std::vector<std::size_t> corners_of(const SideChart& sc, const Side& side);
double loop_edge_length(const SideChart& sc, std::size_t i);
/// Arc-length fractions of the loop positions start..end (cyclic, inclusive);
/// with sc.even_arcs no edge shorter than a quarter of the arc's mean.
std::vector<double> arc_fractions(const SideChart& sc, std::size_t start, std::size_t end);
/// Fills corner_at (aligned between the sides), arc_fraction, corner_fraction.
Status match_corners(Side& S, Side& D);
/// Heights of both sides at one scale (kept only if still exact in float32).
void normalize_heights(SideChart& sc);
/// Both charts of pair c on the unit circle, corners at common angles, Tutte
/// inside (map_pair); then each side's float32 weights from its map, verified,
/// and stored with its uv (weigh_pair). parameterize_pair does both.
using PairMaps = std::array<DiskMap, 2>;
Result<PairMaps> map_pair(const SideChart& a, const SideChart& b, std::uint32_t c, EdgeWeighting weighting);
/// The verified float32 weights of chart sides already weighed, by their map
/// (uv, edge weights) and triangles, which is all the weights depend on: a
/// chart-split pass traces the layout again and most charts come out the
/// same, so their LP is not solved again. One per bake; not thread-safe.
class WeightCache {
 public:
  /// The stored uv and weights for this map and triangles, or null.
  const std::pair<std::vector<float>, std::vector<float>>* find(const DiskMap& map, const std::vector<Tri>& triangles) const;
  void add(const DiskMap& map, const std::vector<Tri>& triangles, std::vector<float> uv, std::vector<float> w);
  std::size_t hits() const { return hits_; }

 private:
  struct Entry {
    DiskMap map;
    std::vector<Tri> triangles;
    std::pair<std::vector<float>, std::vector<float>> weights;
  };
  static std::uint64_t key(const DiskMap& map, const std::vector<Tri>& triangles);
  std::unordered_multimap<std::uint64_t, Entry> entries_;
  mutable std::size_t hits_ = 0;
};
/// Both sides' weights (cache: reuse and remember them; null: solve).
Status weigh_pair(SideChart& a, SideChart& b, std::uint32_t c, const PairMaps& maps, WeightCache* cache = nullptr);
/// weigh_pair; where its weights fail and `weighting` is not uniform, both
/// sides' uniform maps instead (same error as weigh_pair when that fails too).
Status weigh_pair_or_uniform(SideChart& a, SideChart& b, std::uint32_t c, const PairMaps& maps, EdgeWeighting weighting,
                             WeightCache* cache = nullptr);
Status parameterize_pair(SideChart& a, SideChart& b, std::uint32_t c, EdgeWeighting weighting);


/// morph_bake with the pose already known (morph_bake_auto's align_pose,
/// or nullptr: computed where the curve guide needs it).
Result<MorphMesh> morph_bake_posed(const Mesh& source, const Mesh& destination, std::span<const MorphPair> pairs,
                                   const MorphOptions& options, MorphBakeReport* report, const Similarity* pose);
/// The vertex of a face nearest to p (ties: the smaller id). O(F).
std::uint32_t nearest_vertex(const Mesh& mesh, Vec3 p);
/// MorphOptions::pose_pairs (morph/auto.cpp): each pair's destination is the
/// destination point nearest its source point under `pose` (destination ->
/// source frame), no point taken twice. O(pairs^2 V).
std::vector<MorphPair> posed_pairs(const Mesh& destination, std::vector<MorphPair> pairs, const Similarity& pose);

/// The similarity that the mass-spring relaxation of the control points
/// comes to rest at, and the RMS distance left.
struct Relaxed {
  Similarity transform;
  double residual = 0;
};
Relaxed relax(const std::vector<Vec3>& src, const std::vector<Vec3>& dst,
              const std::vector<std::pair<std::uint32_t, std::uint32_t>>& springs);

}  // namespace rtm::morph_detail
