// rt_mesh/bake/primitive.h — the whole bake of one input primitive, as
// `rtmesh bake` runs it: weld -> (repair) -> (Loop subdivision) -> bake_mesh
// -> LOD keys -> key protection -> the greedy removal order. The CLI, the strips and the tests all call
// this one function.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "rt_mesh/asset/baked.h"
#include "rt_mesh/asset/scene.h"
#include "rt_mesh/bake/bake.h"
#include "rt_mesh/core/result.h"

namespace rtm {

struct PrimitiveBakeOptions {
  BakeOptions bake;
  /// Where check_manifold(mesh, true) fails: drop degenerate and duplicate
  /// faces, orient each component, split non-manifold fans into their own
  /// vertices (repair_manifold). glTF input: each split copy is a new
  /// attribute vertex with all of its source vertex's attributes (source_vertex).
  bool repair = false;
  /// Loop-subdivide the input this many times first (OpenSubdiv, limit
  /// surface) and store limit-curvature keys (lod_subdiv). OBJ input only.
  int subdiv = 0;
  /// Also store region-of-interest keys (lod_roi) for these points.
  std::vector<Vec3> roi;
  /// Edges whose dihedral angle exceeds this many degrees are creases: charts
  /// are cut along them like along seams, so chart borders (simplified as
  /// chords between kept vertices) follow them. 0: off.
  double crease_degrees = 0;
  /// The removal order's price counts TEXCOORD_0 and NORMAL where the
  /// primitive has them (RemovalAttributes): a difference of 1 / weight
  /// across a triangle counts like moving the surface by the triangle's
  /// size — what meshopt_simplifyWithAttributes' attribute_weights mean. 0:
  /// not counted.
  double uv_weight = 1.0, normal_weight = 1.0;
  /// Per-chart parameterization by measured error (issue 26): the mesh is
  /// baked with both edge weightings (uniform Tutte and clamped cotangent),
  /// each bake's removal order computed, and every chart takes the map under
  /// which its own interior removals cost less (the area under its error
  /// curve). About 2.5x the bake's charts, weights and removal order. Off:
  /// bake.parameterization for every chart.
  bool choose_parameterization = false;
};

struct PrimitiveBakeReport {
  BakeReport bake;
  bool repaired = false;  ///< repair_manifold() ran
  std::size_t split_vertices = 0, dropped_faces = 0, flipped_faces = 0;
  std::size_t seam_sides = 0;  ///< face sides on a seam (charts cut there; 2 per seam edge)
  std::size_t crease_sides = 0;  ///< further face sides on a crease (crease_degrees)
  std::size_t vertices = 0;   ///< topological vertices the triangles use
  std::size_t triangles = 0;
  double weld_seconds = 0, repair_seconds = 0, subdiv_seconds = 0;
  double lod_keys_seconds = 0;  ///< curvature, roi and subdiv keys
  double protect_seconds = 0;   ///< protect_keys() of each of them
  double lod_greedy_seconds = 0;                    ///< removal_order() (bake/lod_error.h)
  std::size_t greedy_removed = 0, greedy_kept = 0;  ///< its vertices removed / never removed
  std::size_t cotan_charts = 0;  ///< charts with cotangent weights (choose_parameterization)
  double choice_seconds = 0;     ///< choose_parameterization: the second bake and both orders
};

/// Bakes `primitive` (its welded mesh). Repair and subdivision replace the
/// primitive's mesh (new attribute vertices, identity weld), so the baked
/// ids refer to `primitive` as it is on return. Keys: curvature always, roi
/// and subdiv when asked, each protected (runtime/keys.h); the greedy
/// removal order and its errors (lod_greedy, lod_error: bake/lod_error.h). Errors are
/// bake_mesh()'s, repair's or subdivision's, without the primitive's name.
/// Cost: bake_mesh() plus key protection (36 levels of rebuilds, about as
/// long as the bake itself).
Result<BakedMesh> bake_primitive(SourcePrimitive& primitive, const PrimitiveBakeOptions& options,
                                 PrimitiveBakeReport* report = nullptr);

/// Material boundaries: the primitives of one glTF mesh (one per material)
/// that meet along a curve share its positions but are baked apart, so each
/// would simplify the curve its own way and open a crack. Every chart boundary vertex
/// whose position another primitive of the same mesh also holds becomes a
/// corner (kept at every level and every view) in both. `baked[i]` belongs
/// to `primitives[i]`. Returns the number of corners added. O(V) expected.
std::size_t keep_shared_positions(std::span<const SourcePrimitive> primitives, std::span<BakedMesh> baked);

}  // namespace rtm
