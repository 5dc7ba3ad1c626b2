// rt_mesh/asset/morph.h — the data model of a morph between two meshes of
// different connectivity (paper §V.A; docs/DESIGN.md "Morphing"): per union
// vertex its positions and decision weights (w_min) at both ends, per chart
// both ends' uv and weights. Written by the morph bake, read by the runtime's
// morph evaluation (runtime/morph_eval.h).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "rt_mesh/asset/baked.h"
#include "rt_mesh/core/math.h"
#include "rt_mesh/core/result.h"

namespace rtm {

/// One chart of the morph, over union vertices.
struct MorphChart {
  std::vector<std::uint32_t> vertices;  ///< union vertex ids
  std::vector<float> uv0, uv1;          ///< 2 per vertex: at t = 0 and t = 1
  std::vector<float> weight0, weight1;  ///< regular-triangulation weight at both ends
  /// Chart-local indices of the vertices on the unit circle (they move along
  /// it: their angle is interpolated, not their uv).
  std::vector<std::uint32_t> boundary;
};

/// A similarity transform p -> scale * R p + translation (R row-major).
struct Similarity {
  bool operator==(const Similarity&) const = default;
  double scale = 1;
  std::array<double, 9> rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::array<double, 3> translation{0, 0, 0};
  Vec3 apply(Vec3 p) const;
  /// The inverse transform.
  Similarity inverse() const;
  bool identity() const;
};

/// `s` interpolated from the identity (t = 0) to `s` (t = 1): scale^t, the
/// rotation by t times its angle about its axis, t * translation. O(1).
Similarity similarity_at(const Similarity& s, double t);

struct MorphMesh {
  /// Per union vertex: 3D position at t = 0 and t = 1 (the destination end
  /// already aligned), and the decision weight w_min at both ends.
  std::vector<Vec3> position0, position1;
  std::vector<float> decide0, decide1;
  float threshold = 0, negative_weight = -1;
  std::vector<MorphChart> charts;
  /// Union ids [0, source_vertices) are the source's vertices, in order.
  std::uint32_t source_vertices = 0;
  /// Per destination vertex: the union vertex that stands for it at t = 1.
  std::vector<std::uint32_t> destination_vertex;
  std::vector<Tri> source_triangles;       ///< in source (= union) ids
  std::vector<Tri> destination_triangles;  ///< in destination ids
  /// The inputs' own triangles where the bake refined them (a traced layout
  /// splits edges at their midpoints and faces at inner points, so the
  /// added vertices lie on the input's surface and take ids after the
  /// input's own). t = 0 and t = 1 draw these, exactly as given;
  /// source_triangles / destination_triangles above are the refined ones,
  /// which the ends' regular triangulations reproduce and 0 < t < 1 grows
  /// from (the switch at the ends moves no point of the surface). Empty:
  /// nothing was refined on that side.
  std::vector<Tri> source_input_triangles;       ///< in source (= union) ids
  std::vector<Tri> destination_input_triangles;  ///< in destination ids
  Similarity alignment;                    ///< applied to the destination
  /// Where t = 1 stands: the blend (1 - t) position0 + t position1 runs in
  /// the aligned frame (so the mid-morph is not a linear blend of two poses),
  /// and similarity_at(end_pose, t) moves it, so that t = 1 is the
  /// destination as given (end_pose = alignment.inverse(); identity when the
  /// bake kept the aligned end).
  Similarity end_pose;
  std::vector<std::uint32_t> corners;      ///< chart corners (source vertex ids), kept at every t
  /// The path between the ends (docs/DESIGN.md "Morph path"): path_keys
  /// offsets per union vertex, key-major (path_offsets[k * V + v]), added to
  /// the blend at t_k = (k + 1) / (path_keys + 1) and interpolated linearly in
  /// t between keys (zero at t = 0 and 1, so the ends stay exact). The bake
  /// fits them so that the shape at t_k follows each triangle's own rotation
  /// and stretch instead of the straight line between its two ends. Empty
  /// (path_keys = 0): the straight blend.
  std::uint32_t path_keys = 0;
  std::vector<Vec3> path_offsets;
};

/// The most path keys a morph may carry (the engine's vertex layout holds
/// this many offsets).
inline constexpr std::uint32_t kMaxMorphPathKeys = 3;

/// The weight of path key k (0-based) at t: the hat that is 1 at
/// (k + 1) / (keys + 1) and 0 at the neighbouring keys (or the ends). O(1).
double morph_path_weight(std::uint32_t keys, std::uint32_t k, double t);

/// Checks the internal consistency of a morph (sizes, id ranges, finite
/// values, boundary vertices on the unit circle); `where` prefixes the error
/// ("x.gltf: meshes[0].primitives[0]"). O(size).
Status check_morph(const MorphMesh& morph, const std::string& where);

/// Unit area-weighted vertex normals at one end (t = 0: the source's
/// triangles; t = 1: the destination's). A vertex absent at that end takes
/// the normal of the present vertex it coincides with. O(V log V + F).
std::vector<Vec3> morph_vertex_normals(const MorphMesh& morph, bool destination_end);

/// The t = 0 end as an ordinary baked mesh over the union vertices (charts
/// of the source vertices with uv0/weight0, face_chart of the source
/// triangles, corners): what `verify`, `info`, `lod` and `render` read from a
/// morph asset. Rebuilds every chart once (CGAL), O(n log n).
BakedMesh morph_source_baked(const MorphMesh& morph);

/// Positions of every union vertex at t: similarity_at(end_pose, t) applied
/// to (1 - t) p0 + t p1 plus the path offsets at t. O(V).
std::vector<Vec3> morph_positions(const MorphMesh& morph, double t);

}  // namespace rtm
