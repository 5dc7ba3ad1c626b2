// Buffer: creation through the Device (memory-type choice, persistent mapping), moves, retirement.
#include "engine/gpu/device.h"

#include <cassert>
#include <cstring>
#include <string>

namespace rtm::engine {

namespace {

struct MemoryChoice {
  VkMemoryPropertyFlags required, preferred;
};

MemoryChoice choice_for(MemoryUsage u) {
  switch (u) {
    case MemoryUsage::gpu_only: return {VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, 0};
    case MemoryUsage::upload:
      return {VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT, VK_MEMORY_PROPERTY_HOST_COHERENT_BIT};
    case MemoryUsage::readback:
      return {VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT, VK_MEMORY_PROPERTY_HOST_CACHED_BIT};
  }
  return {0, 0};
}

}  // namespace

// ---------------------------------------------------------------- buffers

Result<Buffer> Device::create_buffer(const BufferCreateInfo& info) {
  if (info.size == 0) return make_error("create_buffer: size is 0");
  Buffer b;
  b.device_ = this;
  b.size_ = info.size;
  VkBufferCreateInfo bci{};
  bci.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  bci.size = info.size;
  bci.usage = info.usage;
  bci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  if (VkResult r = vkCreateBuffer(device_, &bci, nullptr, &b.buffer_); r != VK_SUCCESS)
    return vk_error("vkCreateBuffer", r);
  note_created();
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(device_, b.buffer_, &req);
  const MemoryChoice c = choice_for(info.memory);
  auto type = find_memory_type(req.memoryTypeBits, c.required, c.preferred);
  if (!type) return make_error("create_buffer: no memory type with the required properties");
  VkMemoryAllocateInfo ai{};
  ai.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = *type;
  if (VkResult r = vkAllocateMemory(device_, &ai, nullptr, &b.memory_); r != VK_SUCCESS)
    return vk_error("vkAllocateMemory (" + std::to_string(req.size) + " bytes)", r);
  note_created();
  if (VkResult r = vkBindBufferMemory(device_, b.buffer_, b.memory_, 0); r != VK_SUCCESS)
    return vk_error("vkBindBufferMemory", r);
  const VkMemoryPropertyFlags flags = context_.memory_properties().memoryTypes[*type].propertyFlags;
  b.coherent_ = (flags & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT) != 0;
  if (flags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT) {
    if (VkResult r = vkMapMemory(device_, b.memory_, 0, VK_WHOLE_SIZE, 0, &b.mapped_); r != VK_SUCCESS)
      return vk_error("vkMapMemory", r);
  }
  if (info.initial_data) {
    if (!b.mapped_) return make_error("create_buffer: initial_data needs mappable memory (upload or readback)");
    b.write(info.initial_data, static_cast<std::size_t>(info.size));
  }
  return b;
}

Buffer::Buffer(Buffer&& o) noexcept
    : device_(o.device_),
      buffer_(std::exchange(o.buffer_, VK_NULL_HANDLE)),
      memory_(std::exchange(o.memory_, VK_NULL_HANDLE)),
      size_(std::exchange(o.size_, 0)),
      mapped_(std::exchange(o.mapped_, nullptr)),
      coherent_(o.coherent_) {}

Buffer& Buffer::operator=(Buffer&& o) noexcept {
  if (this != &o) {
    reset();
    device_ = o.device_;
    buffer_ = std::exchange(o.buffer_, VK_NULL_HANDLE);
    memory_ = std::exchange(o.memory_, VK_NULL_HANDLE);
    size_ = std::exchange(o.size_, 0);
    mapped_ = std::exchange(o.mapped_, nullptr);
    coherent_ = o.coherent_;
  }
  return *this;
}

void Buffer::reset() {
  if (!device_) return;
  // Freeing the memory unmaps it; both are deferred until no frame uses them.
  device_->destroy_later(std::exchange(buffer_, VK_NULL_HANDLE));
  device_->destroy_later(std::exchange(memory_, VK_NULL_HANDLE));
  mapped_ = nullptr;
  size_ = 0;
}

void Buffer::write(const void* data, std::size_t bytes, std::size_t offset) {
  assert(mapped_ && offset + bytes <= size_);
  std::memcpy(static_cast<char*>(mapped_) + offset, data, bytes);
  flush();
}

void Buffer::flush() {
  if (!coherent_ && memory_) {
    VkMappedMemoryRange range{};
    range.sType = VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE;
    range.memory = memory_;
    range.offset = 0;
    range.size = VK_WHOLE_SIZE;
    vkFlushMappedMemoryRanges(device_->vk(), 1, &range);
  }
}

void Buffer::invalidate() {
  if (coherent_ || !memory_) return;
  VkMappedMemoryRange range{};
  range.sType = VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE;
  range.memory = memory_;
  range.offset = 0;
  range.size = VK_WHOLE_SIZE;
  vkInvalidateMappedMemoryRanges(device_->vk(), 1, &range);
}

}  // namespace rtm::engine
