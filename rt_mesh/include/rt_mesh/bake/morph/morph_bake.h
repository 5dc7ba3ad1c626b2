// rt_mesh/bake/morph/morph_bake.h — the bake of a morph between meshes of different
// connectivity (paper §V.A, docs/DESIGN.md "Morphing"). The data it makes is
// asset/morph.h; its evaluation at t is runtime/morph_eval.h.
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
// triangulations at its interpolated uv (weights at 0 < t < 1: runtime/
// morph_eval.h). At t = 0 this is exactly the source's triangulation, at
// t = 1 exactly the destination's (in its own pose: MorphMesh::end_pose).
// The vertices present at one end only are re-timed so that the inserted
// count goes geometrically between the ends (MorphSchedule), and follow the
// map between the two surfaces instead of converging on a partner.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "rt_mesh/asset/json.h"
#include "rt_mesh/asset/morph.h"
#include "rt_mesh/bake/parameterize.h"
#include "rt_mesh/core/mesh.h"
#include "rt_mesh/core/result.h"
#include "rt_mesh/core/triangulation.h"

namespace rtm {

class Executor;  // runtime/executor.h

/// Pairs for meshes in the same pose: the extreme vertex of each mesh along
/// `count` spread directions (octahedron for <= 6, cube corners for <= 8,
/// icosahedron up to 12) in its bounding box scaled to a cube. `attempt` > 0
/// turns the directions by a pseudo-random rotation, the same for both meshes:
/// `morph-bake --auto-pairs` tries attempts until the chart graphs match.
/// O(V * count).
/// `destination_pose` (e.g. align_pose()) puts the destination into the
/// source's frame for the search; the pairs keep each mesh's own coordinates.
std::vector<MorphPair> spread_pairs(const Mesh& source, const Mesh& destination, std::size_t count,
                                    std::uint32_t attempt = 0, const Similarity& destination_pose = {});

/// Pairs of matched feature points: the tips of each mesh (vertices of high
/// geodesic eccentricity, the average graph distance to 12 far-apart
/// samples, in its top 15 %, spaced by half the source's RMS radius), matched
/// as mutual nearest neighbours in `destination_pose` closer than that
/// radius; then spread extremes (spread_pairs) away from the pairs so far
/// (that radius, else half, else a quarter) up to `count`.
/// `matched` (optional): how many pairs are tips. O(12 V log V).
std::vector<MorphPair> feature_pairs(const Mesh& source, const Mesh& destination, std::size_t count,
                                     const Similarity& destination_pose, std::size_t* matched = nullptr);

/// A similarity that puts the destination into the source's pose and size,
/// independent of how either is placed: area-weighted centres, RMS sizes and
/// principal axes, with every proper axis assignment (signs, order) tried
/// against leaving the destination as it stands; the one with the smallest
/// symmetric mean closest-vertex distance (400 vertices a side) wins, the
/// pose as it stands unless another is 15 % closer. The
/// morph's mass-spring relaxation refines the pose from the pairs afterwards.
/// O(F + 49 * 400^2).
Similarity align_pose(const Mesh& source, const Mesh& destination);

/// How far the destination under `destination_pose` is from the source: the
/// symmetric mean closest-vertex distance (up to 400 vertices a side, as
/// align_pose measures) over the source's bounding-box diagonal. 0 for a
/// mesh and a remesh of it in the same pose; a twist or a bend of it, or a
/// different shape, give more. O(400^2).
double pose_misfit(const Mesh& source, const Mesh& destination, const Similarity& destination_pose);

/// How the two meshes are cut into the same chart graph.
enum class MorphLayout {
  /// Region growing from the pairs (chart i from pair i) when both graphs
  /// come out the same, else traced.
  automatic,
  /// Region growing only: chart i grows from pair i on both meshes; fails
  /// when the two chart graphs differ.
  grown,
  /// Curves between the control points traced in the same order on both
  /// meshes (Praun et al. 2001): the same graph by construction; closed
  /// genus-0 meshes, at least 4 pairs. Closed genus-1 meshes are always
  /// traced, along a grid from their handle loops (no pairs).
  traced,
};

/// When the vertices that exist at one end only fade out or in.
enum class MorphSchedule {
  /// The paper's order (w_min interpolated towards the negative weight), with
  /// the crossing times spread so that the inserted vertex count goes
  /// geometrically from one end's to the other's.
  geometric,
  /// The paper's crossing times as they fall (invalid mappings leave during
  /// the first half, fade-ins arrive during the second).
  paper,
};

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
  /// Keep the destination end where the alignment put it (the source's pose
  /// and size) instead of where it was given: t = 1 is then the aligned
  /// destination. Off: the morph's end pose carries the blend back, t = 1 is
  /// the destination exactly as given.
  bool aligned_end = false;
  /// Each chart pair's Tutte maps; with cotan_clamped, a pair whose float32
  /// weights fail takes uniform maps on both sides.
  EdgeWeighting parameterization = EdgeWeighting::uniform;
  MorphLayout layout = MorphLayout::automatic;
  /// Off by default as a fixed choice (measured in README "Morph quality":
  /// always on is better for a mesh onto a deformed copy of itself, worse
  /// between different shapes); choose_correspondence, the default, bakes it
  /// together with pose_pairs beside the plain bake and keeps the better.
  /// Traced layouts (genus 0): each destination curve follows the source's,
  /// mapped by align_pose and corrected to pass through the destination's
  /// control points, instead of being the destination's own shortest path:
  /// the charts then cover the same parts of both surfaces (where the two
  /// shortest paths went round a feature on different sides, a chart covered
  /// different parts, and the correspondence was off by a limb).
  bool guide_curves = false;
  /// Off by default as a fixed choice, as guide_curves.
  /// morph_bake_auto: each pair's destination point is the destination's
  /// vertex nearest the pair's source point under align_pose, instead of the
  /// matched tip or the spread extreme the pair was chosen with (those were
  /// off by up to 0.9 of the diagonal under a twist: a whole limb swapped).
  bool pose_pairs = false;
  /// morph_bake_auto with guide_curves and pose_pairs both off (genus 0 or
  /// open): bake the plain correspondence and the guided one (both options
  /// on, with no more attempts than the plain one needed), and keep the one
  /// whose middle crumples less (morph_crumpling of the straight blend, then
  /// its path baked; the plain one on a tie or
  /// when the guided one does not bake; no guided bake when the plain one
  /// crumples 0.5 % of the faces or less). Costs the second bake and six
  /// evaluations; off: the plain one only.
  bool choose_correspondence = true;
  /// choose_correspondence: where the two bakes run at once (null: one
  /// after the other on the calling thread). The result is the same either
  /// way; the attempts' progress callback is then called from its threads.
  Executor* executor = nullptr;
  MorphSchedule schedule = MorphSchedule::geometric;
  /// Keys of the path between the ends (bake_morph_path; at most
  /// kMaxMorphPathKeys). 0: the straight blend (1 - t) p0 + t p1, which
  /// shrinks and folds whatever turns between the ends.
  std::uint32_t path_keys = kMaxMorphPathKeys;
};

/// What the morph bake measured (not part of the asset).
struct MorphBakeReport {
  std::size_t invalid_mappings = 0;  ///< source vertices that leave (paper §V.A.3)
  std::size_t fade_ins = 0;          ///< destination vertices nobody maps to
  double relaxation_residual = 0;    ///< RMS control-point distance after alignment
  MorphLayout layout = MorphLayout::grown;  ///< the layout that was used (grown or traced)
  /// Vertices the traced layout added on both meshes together (edge
  /// midpoints around control points, where the curves needed room).
  std::size_t refined_vertices = 0;
  /// Control points the traced layout added inside faces of the layout that
  /// had no room for a diagonal or were too large (Steiner points).
  std::size_t steiner_points = 0;
};

/// Whether two meshes can be morphed at all: both edge-manifold and
/// consistently oriented, the same number of connected components, genus and
/// boundary loops. The error is one line ("genus 1 (source) vs genus 0
/// (destination): a morph needs equal topology"). O(F log F).
Status check_morph_pair(const Mesh& source, const Mesh& destination);

/// Bakes a morph between two edge-manifold, consistently oriented meshes of
/// equal genus and boundary count. `pairs` seed the charts (chart i grows from
/// pair i on both meshes). Closed genus 1: `pairs` must be empty; both meshes
/// are cut open along a meridian and a longitude and the layout is a 3 x 4
/// grid in those coordinates (24 charts). Closed genus g >= 2: no pairs
/// either; both are cut open into one disk along g meridians, g longitudes
/// and g - 1 connectors, and one template triangulation of that (6g - 2)-gon
/// is the layout (9 (6g - 2) charts; up to 8 template variants are tried).
/// Errors say which chart or curve differs between
/// the two chart graphs, or which chart does not verify. Cost: the charting
/// of both meshes, one Tutte solve and one paper LP per chart and side, and
/// two full morph evaluations (t = 0 and 1) for the verification.
Result<MorphMesh> morph_bake(const Mesh& source, const Mesh& destination, std::span<const MorphPair> pairs,
                             const MorphOptions& options = {}, MorphBakeReport* report = nullptr);

/// The morph's path (MorphMesh::path_keys, path_offsets; docs/DESIGN.md
/// "Morph path"): at t_k = (k + 1) / (keys + 1), the positions whose edges,
/// over the triangles drawn at t_k, best follow each triangle's rotation
/// and stretch interpolated from t = 0 to t = 1 (polar decomposition,
/// slerp), as offsets from the straight blend. Replaces any path `morph`
/// had; keys = 0 clears it. Keys in parallel on `executor`. O(keys (one
/// evaluation + a sparse Cholesky solve over the union vertices)).
Status bake_morph_path(MorphMesh& morph, std::uint32_t keys, Executor* executor = nullptr);

/// How much a morph's middle crumples: the largest fraction, over t = 0.25,
/// 0.5 and 0.75, of the faces that intersect another face
/// (self_intersecting_faces). O(3 (evaluation + F log F)).
double morph_crumpling(const MorphMesh& morph);

/// What morph_bake_auto() used.
struct AutoPairsReport {
  std::vector<MorphPair> pairs;  ///< the pairs of the attempt that baked
  std::uint32_t attempts = 0;    ///< bakes tried
  std::size_t feature_points = 0;  ///< pairs of matched tips in `pairs` (0: spread pairs baked)
  Similarity pose;               ///< align_pose(source, destination)
  /// MorphOptions::choose_correspondence: whether the guided correspondence
  /// was kept, and each one's morph_crumpling on the straight blend, before
  /// the path (-1: not baked or not tried).
  bool guided = false;
  double crumpling_plain = -1, crumpling_guided = -1;
};

/// A morph without hand-made pairs: the destination's pose and size are
/// matched to the source's (align_pose); the first attempt takes the
/// feature pairs (feature_pairs(), when at least 2 tips match), then `count`
/// spread pairs (4..12) are tried under up to `max_attempts` rotations of the spread directions
/// until one bakes, two more pairs every four failed attempts (up to 12:
/// smaller charts). The error names the first attempt's failure. By default
/// (MorphOptions::choose_correspondence) this runs twice, plain and guided,
/// and the morph that crumples less is returned (`pairs->guided` says which).
/// `on_failed_attempt` (optional) hears of each attempt that did not bake:
/// its number (from 0) and why, as it happens (a terminal's progress).
Result<MorphMesh> morph_bake_auto(const Mesh& source, const Mesh& destination, std::size_t count,
                                  const MorphOptions& options = {}, MorphBakeReport* report = nullptr,
                                  AutoPairsReport* pairs = nullptr, std::uint32_t max_attempts = 256,
                                  const std::function<void(std::uint32_t, const std::string&)>& on_failed_attempt = {});

/// 2D morph (paper Figure 1): two triangulations of the unit disk (every
/// boundary point on the unit circle) morphed as one chart. The boundary
/// curve is split at three corners: the boundary points nearest to the
/// angles 0, 2pi/3, 4pi/3 on each side. Weights are computed by regularize().
Result<MorphMesh> morph_bake_2d(const Triangulation2& source, const Triangulation2& destination,
                                const MorphOptions& options = {}, MorphBakeReport* report = nullptr);

}  // namespace rtm
