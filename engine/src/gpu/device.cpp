// Device: frames in flight, deferred destruction, memory-type choice, and
// buffer/image creation.
#include "engine/gpu/device.h"

#include <cassert>
#include <cstring>
#include <string>

namespace rtm::engine {

Device::Device(Context& context) : context_(context), device_(context.device()) {}

Result<std::unique_ptr<Device>> Device::create(Context& context) {
  std::unique_ptr<Device> d(new Device(context));
  for (PerFrame& f : d->frames_) {
    VkCommandPoolCreateInfo pci{};
    pci.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
    pci.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
    pci.queueFamilyIndex = context.queue_family();
    if (VkResult r = vkCreateCommandPool(d->device_, &pci, nullptr, &f.pool); r != VK_SUCCESS)
      return vk_error("vkCreateCommandPool", r);
    VkCommandBufferAllocateInfo ai{};
    ai.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
    ai.commandPool = f.pool;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    if (VkResult r = vkAllocateCommandBuffers(d->device_, &ai, &f.cmd); r != VK_SUCCESS)
      return vk_error("vkAllocateCommandBuffers", r);
    VkFenceCreateInfo fci{};
    fci.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
    if (VkResult r = vkCreateFence(d->device_, &fci, nullptr, &f.fence); r != VK_SUCCESS)
      return vk_error("vkCreateFence", r);
  }
  return d;
}

Device::~Device() {
  (void)wait_idle();
  assert(live_ == 0 && "a Buffer/Image/Unique outlived its Device");
  for (PerFrame& f : frames_) {
    if (f.fence) vkDestroyFence(device_, f.fence, nullptr);
    if (f.pool) vkDestroyCommandPool(device_, f.pool, nullptr);  // frees f.cmd
  }
}

// ---------------------------------------------------------------- frames

Status Device::wait_slot(PerFrame& f) {
  if (!f.pending) return {};
  if (VkResult r = vkWaitForFences(device_, 1, &f.fence, VK_TRUE, UINT64_MAX); r != VK_SUCCESS)
    return vk_error("vkWaitForFences", r);
  f.pending = false;
  return {};
}

Result<VkCommandBuffer> Device::begin_frame() {
  assert(!recording_ && "begin_frame() twice without end_frame()");
  {
    // retire() reads frame_number_ (through current()) from any thread.
    std::lock_guard lock(deletion_mutex_);
    ++frame_number_;
  }
  PerFrame& f = current();
  if (Status s = wait_slot(f); !s) return s.error();
  {
    // Swap out under the lock; destroy outside it (destroy_later may be called concurrently).
    DeletionList list;
    {
      std::lock_guard lock(deletion_mutex_);
      std::swap(list, f.deletions);
    }
    run_deletions(list);
  }
  if (VkResult r = vkResetCommandPool(device_, f.pool, 0); r != VK_SUCCESS) return vk_error("vkResetCommandPool", r);
  VkCommandBufferBeginInfo bi{};
  bi.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  if (VkResult r = vkBeginCommandBuffer(f.cmd, &bi); r != VK_SUCCESS) return vk_error("vkBeginCommandBuffer", r);
  recording_ = true;
  return f.cmd;
}

Result<FrameTicket> Device::end_frame() {
  assert(recording_ && "end_frame() without begin_frame()");
  recording_ = false;
  PerFrame& f = current();
  if (VkResult r = vkEndCommandBuffer(f.cmd); r != VK_SUCCESS) return vk_error("vkEndCommandBuffer", r);
  if (VkResult r = vkResetFences(device_, 1, &f.fence); r != VK_SUCCESS) return vk_error("vkResetFences", r);
  VkSubmitInfo si{};
  si.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
  si.commandBufferCount = 1;
  si.pCommandBuffers = &f.cmd;
  if (VkResult r = vkQueueSubmit(context_.queue(), 1, &si, f.fence); r != VK_SUCCESS)
    return vk_error("vkQueueSubmit", r);
  f.submitted = frame_number_;
  f.pending = true;
  return f.submitted;
}

Status Device::wait(FrameTicket ticket) {
  if (ticket == 0) return {};
  PerFrame& f = frames_[ticket % kFramesInFlight];
  // A slot reused by a later frame was waited for before the reuse.
  if (f.submitted != ticket) return {};
  return wait_slot(f);
}

bool Device::is_complete(FrameTicket ticket) {
  if (ticket == 0) return true;
  if (ticket > frame_number_ || (ticket == frame_number_ && recording_)) return false;
  PerFrame& f = frames_[ticket % kFramesInFlight];
  if (f.submitted != ticket || !f.pending) return true;
  if (vkGetFenceStatus(device_, f.fence) != VK_SUCCESS) return false;
  f.pending = false;
  return true;
}

Status Device::wait_idle() {
  assert(!recording_);
  for (PerFrame& f : frames_)
    if (Status s = wait_slot(f); !s) return s;
  for (PerFrame& f : frames_) {
    DeletionList list;
    {
      std::lock_guard lock(deletion_mutex_);
      std::swap(list, f.deletions);
    }
    run_deletions(list);
  }
  return {};
}

// ---------------------------------------------------------------- deletion

void Device::note_created(int64_t n) {
  std::lock_guard lock(deletion_mutex_);
  live_ += n;
}

int64_t Device::live_objects() const {
  std::lock_guard lock(deletion_mutex_);
  return live_;
}

template <class T>
void Device::retire(std::vector<T> DeletionList::*member, T h) {
  if (h == T{}) return;
  std::lock_guard lock(deletion_mutex_);
  (current().deletions.*member).push_back(h);
  --live_;
}

void Device::destroy_later(VkBuffer h) { retire(&DeletionList::buffers, h); }
void Device::destroy_later(VkImage h) { retire(&DeletionList::images, h); }
void Device::destroy_later(VkImageView h) { retire(&DeletionList::image_views, h); }
void Device::destroy_later(VkDeviceMemory h) { retire(&DeletionList::memory, h); }
void Device::destroy_later(VkFramebuffer h) { retire(&DeletionList::framebuffers, h); }
void Device::destroy_later(VkRenderPass h) { retire(&DeletionList::render_passes, h); }
void Device::destroy_later(VkPipeline h) { retire(&DeletionList::pipelines, h); }
void Device::destroy_later(VkPipelineLayout h) { retire(&DeletionList::pipeline_layouts, h); }
void Device::destroy_later(VkShaderModule h) { retire(&DeletionList::shader_modules, h); }
void Device::destroy_later(VkSampler h) { retire(&DeletionList::samplers, h); }
void Device::destroy_later(VkDescriptorSetLayout h) { retire(&DeletionList::set_layouts, h); }
void Device::destroy_later(VkDescriptorPool h) { retire(&DeletionList::descriptor_pools, h); }

void Device::run_deletions(DeletionList& l) {
  // Views and framebuffers before the images they reference; memory last.
  for (auto h : l.framebuffers) vkDestroyFramebuffer(device_, h, nullptr);
  for (auto h : l.pipelines) vkDestroyPipeline(device_, h, nullptr);
  for (auto h : l.pipeline_layouts) vkDestroyPipelineLayout(device_, h, nullptr);
  for (auto h : l.shader_modules) vkDestroyShaderModule(device_, h, nullptr);
  for (auto h : l.descriptor_pools) vkDestroyDescriptorPool(device_, h, nullptr);  // frees its sets
  for (auto h : l.set_layouts) vkDestroyDescriptorSetLayout(device_, h, nullptr);
  for (auto h : l.samplers) vkDestroySampler(device_, h, nullptr);
  for (auto h : l.render_passes) vkDestroyRenderPass(device_, h, nullptr);
  for (auto h : l.image_views) vkDestroyImageView(device_, h, nullptr);
  for (auto h : l.images) vkDestroyImage(device_, h, nullptr);
  for (auto h : l.buffers) vkDestroyBuffer(device_, h, nullptr);
  for (auto h : l.memory) vkFreeMemory(device_, h, nullptr);
  l = {};
}

// ---------------------------------------------------------------- memory

std::optional<uint32_t> Device::find_memory_type(uint32_t type_bits, VkMemoryPropertyFlags required,
                                                 VkMemoryPropertyFlags preferred) const {
  const auto& mp = context_.memory_properties();
  std::optional<uint32_t> fallback;
  for (uint32_t i = 0; i < mp.memoryTypeCount; ++i) {
    if (!(type_bits & (1u << i))) continue;
    const VkMemoryPropertyFlags flags = mp.memoryTypes[i].propertyFlags;
    if ((flags & required) != required) continue;
    if ((flags & preferred) == preferred) return i;
    if (!fallback) fallback = i;
  }
  return fallback;
}

Result<Unique<VkDeviceMemory>> Device::allocate_memory(const VkMemoryRequirements& req, VkMemoryPropertyFlags required,
                                                       VkMemoryPropertyFlags preferred, const char* what,
                                                       VkMemoryPropertyFlags* flags) {
  const auto type = find_memory_type(req.memoryTypeBits, required, preferred);
  if (!type) return make_error(std::string(what) + ": no memory type with the required properties");
  VkMemoryAllocateInfo ai{};
  ai.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = *type;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  if (VkResult r = vkAllocateMemory(device_, &ai, nullptr, &memory); r != VK_SUCCESS)
    return vk_error(std::string("vkAllocateMemory (") + what + ", " + std::to_string(req.size) + " bytes)", r);
  if (flags) *flags = context_.memory_properties().memoryTypes[*type].propertyFlags;
  return own(memory);
}

}  // namespace rtm::engine
