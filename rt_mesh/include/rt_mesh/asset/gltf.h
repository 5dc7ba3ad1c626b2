// rt_mesh/asset/gltf.h — mesh input (.obj/.gltf/.glb) and the baked asset
// (glTF 2.0 with primitive.extras.rtmesh), docs/DESIGN.md "Asset format".
// tinygltf stays inside src/asset/.
//
// Untrusted input: every read is sandboxed (no file outside the asset's
// folder, no URI scheme but data:, a size limit on declared buffers) and
// checked (every accessor, index and count) before a byte is copied; errors
// name the file and the element.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>

#include "rt_mesh/asset/baked.h"
#include "rt_mesh/asset/morph.h"
#include "rt_mesh/asset/scene.h"
#include "rt_mesh/core/result.h"

namespace rtm {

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
/// O(file size).
Result<SourceScene> load_source(const std::filesystem::path& path, const LoadLimits& limits = {});

/// The one triangle primitive of a file as a position-only mesh: load_source,
/// welded by position (welded_mesh), unused vertices dropped — what a morph
/// takes. A file with no or several triangle primitives is an error naming
/// the file and the count. O(file size).
Result<Mesh> load_single_mesh(const std::filesystem::path& path, const LoadLimits& limits = {});

/// Writes the baked asset: the input's glTF document (or a new one for OBJ)
/// with full-detail indices, POSITION/NORMAL (computed if absent) and
/// TEXCOORD_0 kept, and primitive.extras.rtmesh with all bulk data in
/// buffers, through write_file_atomically(). `baked[i]` belongs to
/// scene.primitives[i], its ids are attribute ids. Refuses to overwrite the
/// input. O(size).
Status write_asset(const SourceScene& scene, std::span<const BakedMesh> baked, const std::filesystem::path& out);

/// Writes a morph asset (docs/DESIGN.md "Asset format"): one primitive over
/// the union vertices, POSITION at t = 0 with the t = 1 positions (and
/// normals) as morph target 0, the source triangles as indices, extras.rtmesh
/// with the t = 0 charts and extras.rtmesh.morph with both ends of every
/// chart. O(size) plus one rebuild per chart (morph_source_baked).
Status write_morph_asset(const MorphMesh& morph, const std::filesystem::path& out);

/// Reads a baked asset, rejecting unknown extras versions, out-of-range
/// accessor indices, wrong component types, NaN/inf values and inconsistent
/// counts with an error that names the element. LOD keys the asset does not
/// hold stay empty (runtime/keys.h chooses a fallback). O(file size).
Result<Asset> load_asset(const std::filesystem::path& path, const LoadLimits& limits = {});

}  // namespace rtm
