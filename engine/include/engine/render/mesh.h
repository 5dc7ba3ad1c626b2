// engine/mesh.h — a mesh on the GPU: one vertex buffer (MeshVertex) and one
// uint32 index buffer that the rt_mesh rebuild replaces whenever connectivity
// changes (docs/DESIGN.md "Runtime and threading").
//
// Replacing the index buffer retires the old one through the Device's
// per-frame deletion list, so a frame still in flight keeps reading it.
#pragma once

#include <cstdint>
#include <span>

#include "engine/gpu/buffer.h"
#include "engine/gpu/device.h"
#include "engine/render/pipeline.h"
#include "rt_mesh/core/result.h"

namespace rtm::engine {

struct GpuMesh {
  Buffer vertices;
  Buffer indices;
  uint32_t vertex_count = 0;
  uint32_t index_count = 0;
};

/// Uploads vertices and triangle-list indices (host-visible memory: fine on
/// lavapipe, where all memory is host memory). Fails when there are no
/// vertices, when indices.size() is not a multiple of 3, or when an index is
/// out of range (names the first one). An empty index list is allowed (draws
/// nothing).
Result<GpuMesh> upload_mesh(Device& device, std::span<const MeshVertex> vertices,
                            std::span<const uint32_t> indices);

/// Swaps in a new index list (same checks); the old buffer is retired, not
/// destroyed, so frames in flight are unaffected.
Status replace_indices(Device& device, GpuMesh& mesh, std::span<const uint32_t> indices);

}  // namespace rtm::engine
