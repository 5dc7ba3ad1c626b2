// engine/handle.h — a move-only owner of one non-dispatchable Vulkan handle.
//
// Granite style: objects are made only by the Device, and a handle going out of
// scope does not destroy the object at once; it queues it on the current
// frame's deletion list (Device::destroy_later), which the Device carries out
// when that frame's fence has signalled, so no frame still in flight can use it.
//
// Precondition: the Device outlives every handle it made.
#pragma once

#include <utility>

namespace rtm::engine {

class Device;

template <class T>
class Unique {
 public:
  Unique() = default;
  Unique(Device* device, T handle) : device_(device), handle_(handle) {}
  Unique(const Unique&) = delete;
  Unique& operator=(const Unique&) = delete;
  Unique(Unique&& o) noexcept : device_(o.device_), handle_(std::exchange(o.handle_, T{})) {}
  Unique& operator=(Unique&& o) noexcept {
    if (this != &o) {
      reset();
      device_ = o.device_;
      handle_ = std::exchange(o.handle_, T{});
    }
    return *this;
  }
  ~Unique() { reset(); }

  T get() const { return handle_; }
  explicit operator bool() const { return handle_ != T{}; }
  /// Queues the object for destruction (deferred to the frame's fence).
  void reset();

 private:
  Device* device_ = nullptr;
  T handle_{};
};

}  // namespace rtm::engine
