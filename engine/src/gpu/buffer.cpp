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
  VkBuffer buffer = VK_NULL_HANDLE;
  if (VkResult r = vkCreateBuffer(device_, &bci, nullptr, &buffer); r != VK_SUCCESS)
    return vk_error("vkCreateBuffer", r);
  b.buffer_ = own(buffer);
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(device_, buffer, &req);
  const MemoryChoice c = choice_for(info.memory);
  VkMemoryPropertyFlags flags = 0;
  auto memory = allocate_memory(req, c.required, c.preferred, "create_buffer", &flags);
  if (!memory) return memory.error();
  b.memory_ = std::move(memory).value();
  if (VkResult r = vkBindBufferMemory(device_, buffer, b.memory_.get(), 0); r != VK_SUCCESS)
    return vk_error("vkBindBufferMemory", r);
  b.coherent_ = (flags & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT) != 0;
  b.memory_flags_ = flags;
  if (flags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT) {
    if (VkResult r = vkMapMemory(device_, b.memory_.get(), 0, VK_WHOLE_SIZE, 0, &b.mapped_); r != VK_SUCCESS)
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
      buffer_(std::move(o.buffer_)),
      memory_(std::move(o.memory_)),
      size_(std::exchange(o.size_, 0)),
      mapped_(std::exchange(o.mapped_, nullptr)),
      coherent_(o.coherent_),
      memory_flags_(o.memory_flags_) {}

Buffer& Buffer::operator=(Buffer&& o) noexcept {
  if (this != &o) {
    reset();
    device_ = o.device_;
    buffer_ = std::move(o.buffer_);
    memory_ = std::move(o.memory_);
    size_ = std::exchange(o.size_, 0);
    mapped_ = std::exchange(o.mapped_, nullptr);
    coherent_ = o.coherent_;
    memory_flags_ = o.memory_flags_;
  }
  return *this;
}

Buffer::~Buffer() { reset(); }

void Buffer::reset() {
  // Freeing the memory unmaps it; both are deferred until no frame uses them.
  buffer_.reset();
  memory_.reset();
  mapped_ = nullptr;
  size_ = 0;
}

void Buffer::write(const void* data, std::size_t bytes, std::size_t offset) {
  assert(mapped_ && offset + bytes <= size_);
  std::memcpy(static_cast<char*>(mapped_) + offset, data, bytes);
  flush();
}

void Buffer::flush() { sync_mapped(true); }
void Buffer::invalidate() { sync_mapped(false); }

void Buffer::sync_mapped(bool flush) {
  if (coherent_ || !memory_) return;
  VkMappedMemoryRange range{};
  range.sType = VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE;
  range.memory = memory_.get();
  range.offset = 0;
  range.size = VK_WHOLE_SIZE;
  if (flush) vkFlushMappedMemoryRanges(device_->vk(), 1, &range);
  else vkInvalidateMappedMemoryRanges(device_->vk(), 1, &range);
}

}  // namespace rtm::engine
