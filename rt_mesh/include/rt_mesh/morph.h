// rt_mesh/morph.h — morphing between meshes of different connectivity
// (paper §V.A, DESIGN.md "Morphing").
//
// The bake cuts both meshes into the same chart graph (region growing from
// control-point pairs), parameterizes each pair of corresponding charts onto
// the unit disk with the corners at the same angles on both sides, computes
// regular-triangulation weights on each side, and maps every vertex to a
// partner on the other side: corners to corners, boundary curves by
// arc-length fraction, interior vertices to the nearest vertex in the common
// parameter domain. A partner that several vertices map to keeps only its
// nearest one ("valid"); the others are invalid mappings whose weight goes to
// a negative value, and destination vertices that nobody maps to fade in the
// same way, mirrored. The union of both vertex sets is what the runtime
// triangulates: at t, every vertex whose interpolated decision weight (w_min
// over its charts) reaches the threshold is inserted into its charts' regular
// triangulations at its interpolated uv and weight. At t = 0 this is exactly
// the source's triangulation, at t = 1 exactly the destination's.
#pragma once
#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>
#include "rt_mesh/bake.h"
#include "rt_mesh/mesh.h"
#include "rt_mesh/parameterize.h"
#include "rt_mesh/result.h"
#include "rt_mesh/triangulation.h"

namespace rtm {

/// A control point on each mesh, in that mesh's own coordinates.
struct MorphPair {
  Vec3 source, destination;
};

/// Reads `{"pairs": [{"source": [x,y,z], "destination": [x,y,z]}, ...]}`.
/// Errors name the file and the pair.
Result<std::vector<MorphPair>> load_pairs(const std::filesystem::path& path);

/// Pairs for meshes in the same pose: the extreme vertex of each mesh along
/// `count` spread directions (octahedron for <= 6, cube corners for <= 8,
/// icosahedron up to 12) in its bounding box scaled to a cube. `attempt` > 0
/// turns the directions by a pseudo-random rotation, the same for both meshes:
/// `morph-bake --auto-pairs` tries attempts until the chart graphs match.
std::vector<MorphPair> spread_pairs(const Mesh& source, const Mesh& destination, std::size_t count,
                                    std::uint32_t attempt = 0);

struct MorphOptions {
  /// Weight an invalid mapping (and a fading-in vertex at the other end)
  /// goes to, in units of its chart's weight range below the chart's
  /// smallest weight (the paper's user-defined negative value). < threshold.
  float negative_weight = -1.0f;
  /// A vertex is inserted at t iff its interpolated w_min >= threshold (same
  /// units; valid vertices stay >= 0 at every t). In (negative_weight, 0].
  float threshold = 0.0f;
  /// Mass-spring relaxation of the control points, giving a rigid motion
  /// plus uniform scale that is applied to the destination's positions.
  bool align = true;
  EdgeWeighting parameterization = EdgeWeighting::uniform;
};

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
  double scale = 1;
  std::array<double, 9> rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::array<double, 3> translation{0, 0, 0};
  Vec3 apply(Vec3 p) const;
};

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
  Similarity alignment;                    ///< applied to the destination
  /// Statistics of the bake.
  std::vector<std::uint32_t> corners;  ///< chart corners (source vertex ids), kept at every t
  std::size_t invalid_mappings = 0, fade_ins = 0;
  double relaxation_residual = 0;  ///< RMS control-point distance after alignment
};

/// Bakes a morph between two edge-manifold, consistently oriented meshes of
/// equal genus and boundary count. `pairs` seed the charts (chart i grows from
/// pair i on both meshes). Errors say which chart or curve differs between
/// the two chart graphs, or which chart does not verify.
Result<MorphMesh> morph_bake(const Mesh& source, const Mesh& destination, std::span<const MorphPair> pairs,
                             const MorphOptions& options = {});

/// 2D morph (paper Figure 1): two triangulations of the unit disk (every
/// boundary point on the unit circle) morphed as one chart. The boundary
/// curve is split at three corners: the boundary points nearest to the
/// angles 0, 2pi/3, 4pi/3 on each side. Weights are computed by regularize().
Result<MorphMesh> morph_bake_2d(const Triangulation2& source, const Triangulation2& destination,
                                const MorphOptions& options = {});

struct MorphFrameStats {
  std::size_t inserted = 0;  ///< chart vertices inserted (a boundary vertex counts in each chart)
  std::size_t hidden = 0;    ///< inserted but not a vertex of the regular triangulation
  std::size_t dropped = 0;   ///< interior vertices outside the chart's inserted boundary polygon
};

/// The points one chart triangulates at t: interpolated uv and weight of
/// every inserted vertex, with its union id. Interior vertices that would
/// fall outside the convex polygon of the chart's inserted boundary vertices
/// are dropped (they would open a crack along the neighbouring chart).
void morph_chart_points(const MorphMesh& morph, std::size_t chart, double t, std::vector<Vec2>& uv,
                        std::vector<double>& weights, std::vector<std::uint32_t>& ids,
                        MorphFrameStats* stats = nullptr);

/// Triangles (union ids) of every chart at t in [0, 1], counter-clockwise in
/// the chart's domain. Safe to call from several threads at once.
std::vector<std::vector<Tri>> morph_chart_triangles(const MorphMesh& morph, double t,
                                                    MorphFrameStats* stats = nullptr);

/// The same, concatenated: the whole mesh at t.
std::vector<Tri> morph_triangles(const MorphMesh& morph, double t, MorphFrameStats* stats = nullptr);

/// Unit area-weighted vertex normals at one end (t = 0: the source's
/// triangles; t = 1: the destination's). A vertex absent at that end takes
/// the normal of the present vertex it coincides with.
std::vector<Vec3> morph_vertex_normals(const MorphMesh& morph, bool destination_end);

/// The t = 0 end as an ordinary baked mesh over the union vertices (charts
/// of the source vertices with uv0/weight0, face_chart of the source
/// triangles, corners): what `verify`, `info`, `lod` and `render` read from a
/// morph asset.
BakedMesh morph_source_baked(const MorphMesh& morph);

/// Checks the internal consistency of a morph (sizes, id ranges, finite
/// values); `where` prefixes the error ("x.gltf: meshes[0].primitives[0]").
Status check_morph(const MorphMesh& morph, const std::string& where);

/// Positions of every union vertex at t: (1 - t) p0 + t p1.
std::vector<Vec3> morph_positions(const MorphMesh& morph, double t);

}  // namespace rtm
