// engine/gpu/buffer.h — a GPU buffer with its own memory, made by Device::create_buffer.
//
// Move-only. Destroying (or reset()) retires the VkBuffer and its memory through
// the Device's per-frame deletion list; see device.h.
#pragma once

#include <vulkan/vulkan.h>

#include <cstddef>
#include <cstdint>

#include "engine/gpu/handle.h"

namespace rtm::engine {

class Device;

/// Where the memory lives. One allocation per buffer (simple, enough here).
enum class MemoryUsage {
  gpu_only,  // DEVICE_LOCAL; not mapped
  upload,    // HOST_VISIBLE (coherent preferred), persistently mapped; CPU writes, GPU reads
  readback,  // HOST_VISIBLE (cached preferred), persistently mapped; GPU writes, CPU reads
};

struct BufferCreateInfo {
  VkDeviceSize size = 0;  // > 0
  VkBufferUsageFlags usage = 0;
  MemoryUsage memory = MemoryUsage::upload;
  /// When set (and memory is mappable), the first `size` bytes are copied in.
  const void* initial_data = nullptr;
};

class Buffer {
 public:
  Buffer() = default;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;
  Buffer(Buffer&& o) noexcept;
  Buffer& operator=(Buffer&& o) noexcept;
  ~Buffer();

  VkBuffer vk() const { return buffer_.get(); }
  VkDeviceSize size() const { return size_; }
  explicit operator bool() const { return static_cast<bool>(buffer_); }
  /// Mapped pointer; nullptr for gpu_only.
  void* mapped() const { return mapped_; }
  /// The property flags of the memory type it lives in.
  VkMemoryPropertyFlags memory_flags() const { return memory_flags_; }
  /// Copies bytes into a mapped buffer and flushes them if the memory is not
  /// coherent. Precondition: mapped(), offset + bytes <= size().
  void write(const void* data, std::size_t bytes, std::size_t offset = 0);
  /// Makes CPU writes made through mapped() visible to the device on
  /// non-coherent memory (no-op on coherent memory). Any thread that owns the
  /// buffer's contents at the time.
  void flush();
  /// Makes GPU writes visible to mapped() reads on non-coherent memory; call
  /// after the frame that wrote it has completed (Device::wait).
  void invalidate();
  /// Retires the buffer now (deferred destruction).
  void reset();

 private:
  friend class Device;
  /// vkFlushMappedMemoryRanges or vkInvalidateMappedMemoryRanges of the whole
  /// memory, when it is not coherent.
  void sync_mapped(bool flush);

  Device* device_ = nullptr;
  Unique<VkBuffer> buffer_;
  Unique<VkDeviceMemory> memory_;
  VkDeviceSize size_ = 0;
  void* mapped_ = nullptr;
  bool coherent_ = true;
  VkMemoryPropertyFlags memory_flags_ = 0;
};

}  // namespace rtm::engine
