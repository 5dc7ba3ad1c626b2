// GpuMesh: upload and index-buffer replacement with range checks.
#include "engine/render/mesh.h"

#include <string>

namespace rtm::engine {

namespace {

Status check_indices(std::span<const uint32_t> indices, uint32_t vertex_count) {
  if (indices.size() % 3 != 0)
    return make_error("indices: size " + std::to_string(indices.size()) + " is not a multiple of 3");
  if (indices.size() > UINT32_MAX) return make_error("indices: more than 2^32-1 entries");
  for (std::size_t i = 0; i < indices.size(); ++i)
    if (indices[i] >= vertex_count)
      return make_error("indices[" + std::to_string(i) + "] = " + std::to_string(indices[i]) +
                        " is out of range (" + std::to_string(vertex_count) + " vertices)");
  return {};
}

Result<Buffer> make_index_buffer(Device& device, std::span<const uint32_t> indices) {
  // A zero-sized buffer is invalid; keep a 3-index placeholder for an empty list.
  static const uint32_t kEmpty[3] = {0, 0, 0};
  const bool empty = indices.empty();
  return device.create_buffer({empty ? sizeof(kEmpty) : indices.size_bytes(), VK_BUFFER_USAGE_INDEX_BUFFER_BIT,
                               MemoryUsage::upload, empty ? kEmpty : indices.data()});
}

}  // namespace

Result<GpuMesh> upload_mesh(Device& device, std::span<const MeshVertex> vertices,
                            std::span<const uint32_t> indices) {
  if (vertices.empty()) return make_error("upload_mesh: no vertices");
  if (vertices.size() > UINT32_MAX) return make_error("upload_mesh: more than 2^32-1 vertices");
  const auto vertex_count = static_cast<uint32_t>(vertices.size());
  if (Status s = check_indices(indices, vertex_count); !s) return s.error();
  GpuMesh mesh;
  auto vb = device.create_buffer(
      {vertices.size_bytes(), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, MemoryUsage::upload, vertices.data()});
  if (!vb) return vb.error();
  auto ib = make_index_buffer(device, indices);
  if (!ib) return ib.error();
  mesh.vertices = std::move(vb).value();
  mesh.indices = std::move(ib).value();
  mesh.vertex_count = vertex_count;
  mesh.index_count = static_cast<uint32_t>(indices.size());
  return mesh;
}

Status replace_indices(Device& device, GpuMesh& mesh, std::span<const uint32_t> indices) {
  if (Status s = check_indices(indices, mesh.vertex_count); !s) return s;
  auto ib = make_index_buffer(device, indices);
  if (!ib) return ib.error();
  mesh.indices = std::move(ib).value();  // the old buffer goes on the current frame's deletion list
  mesh.index_count = static_cast<uint32_t>(indices.size());
  return {};
}

}  // namespace rtm::engine
