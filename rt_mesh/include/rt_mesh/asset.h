// rt_mesh/asset.h — mesh input (.obj/.gltf/.glb) and the baked asset (glTF 2.0
// with extras.rtmesh), DESIGN.md "Asset format". tinygltf stays inside
// asset_gltf.cpp.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "rt_mesh/bake.h"
#include "rt_mesh/mesh.h"
#include "rt_mesh/morph.h"
#include "rt_mesh/result.h"

namespace rtm {

/// One triangle primitive of the input, in its own attribute-vertex ids.
struct SourcePrimitive {
  std::string name;  ///< "mesh 0 (Truck) primitive 1", or the OBJ file name
  Mesh mesh;         ///< positions and triangles as in the file (attribute vertices)
  /// Per attribute vertex: its topological representative — the smallest
  /// attribute vertex id with exactly the same position (glTF splits
  /// vertices at uv seams; topology welds them).
  std::vector<std::uint32_t> weld;
  int gltf_mesh = -1, gltf_primitive = -1;  ///< -1 for OBJ input
};

struct SourceScene {
  std::filesystem::path path;
  std::vector<SourcePrimitive> primitives;
  std::vector<std::string> notes;  ///< e.g. "mesh 2 primitive 0: mode LINES skipped"
  std::shared_ptr<void> document;  ///< the parsed glTF document (opaque), null for OBJ
};

/// The default limit on a declared buffer size: $RTMESH_MAX_BUFFER_BYTES when
/// it is a positive integer, else 1 GiB. (`rtmesh` refuses to start when the
/// variable is set to anything else.)
std::uint64_t default_max_buffer_bytes();

/// Limits for reading untrusted files: a buffer whose declared byteLength
/// exceeds the limit, or the bytes actually there (file, data URI, GLB BIN
/// chunk), is refused before anything is read.
struct LoadLimits {
  std::uint64_t max_buffer_bytes = default_max_buffer_bytes();  ///< refuse larger declared buffers
};

/// Reads every triangle primitive of every mesh (.gltf/.glb) or the OBJ.
/// Other primitive modes are skipped with a note. Errors name the file and
/// element: "truck.glb: accessors[7]: count 90 exceeds its buffer view".
Result<SourceScene> load_source(const std::filesystem::path& path, const LoadLimits& limits = {});

/// The whole mesh of the scene with positions welded: the input of the bake
/// (topological vertices only), per primitive.
Mesh welded_mesh(const SourcePrimitive& primitive);

struct AssetPrimitive {
  SourcePrimitive source;  ///< positions and full-detail indices as stored
  BakedMesh baked;         ///< charts, corners (in attribute vertex ids)
  /// Morph assets (`rtmesh morph-bake`): the morph over the primitive's
  /// vertices (the union of source and destination vertices); `baked` is its
  /// t = 0 end. Null for an ordinary asset.
  std::shared_ptr<const MorphMesh> morph;
};

struct Asset {
  std::filesystem::path path;
  std::vector<AssetPrimitive> primitives;
};

/// Writes the baked asset: the input's glTF document (or a new one for OBJ)
/// with full-detail indices, POSITION/NORMAL (computed if absent) and
/// TEXCOORD_0 kept, and primitive.extras.rtmesh with all bulk data in
/// buffers. Written to a temporary file next to `out`, then renamed.
/// `baked[i]` belongs to scene.primitives[i], its ids are attribute ids.
Status write_asset(const SourceScene& scene, std::span<const BakedMesh> baked, const std::filesystem::path& out);

/// Writes a morph asset (DESIGN.md "Asset format"): one primitive over the
/// union vertices, POSITION at t = 0 with the t = 1 positions (and normals)
/// as morph target 0, the source triangles as indices, extras.rtmesh with the
/// t = 0 charts and extras.rtmesh.morph with both ends of every chart.
Status write_morph_asset(const MorphMesh& morph, const std::filesystem::path& out);

/// Reads a baked asset, rejecting unknown extras versions, out-of-range
/// accessor indices, wrong component types, NaN/inf values and inconsistent
/// counts with an error that names the element.
Result<Asset> load_asset(const std::filesystem::path& path, const LoadLimits& limits = {});

}  // namespace rtm
