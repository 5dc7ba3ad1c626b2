// The rebuild scheduler and its serial tasks (runtime/scheduler.h).
#include "rt_mesh/runtime/scheduler.h"

namespace rtm {

RebuildScheduler::RebuildScheduler(std::size_t threads)
    : own_(std::make_unique<ThreadPool>(threads)), executor_(own_.get()) {}

RebuildScheduler::RebuildScheduler(Executor& executor) : executor_(&executor) {}

RebuildScheduler::~RebuildScheduler() = default;  // the pool runs what is queued, then joins

RebuildScheduler& RebuildScheduler::shared() {
  static RebuildScheduler* s = new RebuildScheduler();  // never destroyed: instances may outlive statics
  return *s;
}

struct SerialTask::State {
  Executor* executor = nullptr;
  std::function<void()> fn;
  std::mutex mutex;
  std::condition_variable cv;
  bool queued = false;     // a job for it is in the executor's queue
  bool running = false;    // fn is running
  bool again = false;      // kicked while running: queue once more after
  bool cancelled = false;
};

SerialTask::SerialTask(RebuildScheduler& scheduler, std::function<void()> fn) : state_(std::make_shared<State>()) {
  state_->executor = &scheduler.executor();
  state_->fn = std::move(fn);
}

SerialTask::~SerialTask() { cancel(); }

void SerialTask::kick() {
  State& s = *state_;
  {
    std::lock_guard lock(s.mutex);
    if (s.cancelled || s.queued) return;
    if (s.running) {
      s.again = true;
      return;
    }
    s.queued = true;
  }
  s.executor->submit([st = state_] { run(st); });
}

void SerialTask::run(const std::shared_ptr<State>& st) {
  State& s = *st;
  {
    std::lock_guard lock(s.mutex);
    s.queued = false;
    if (s.cancelled) return;
    s.running = true;
  }
  // Exceptions are the function's to handle; one escaping here would reach
  // the executor's thread, so stop it and keep the task consistent.
  try {
    s.fn();
  } catch (...) {
  }
  bool resubmit = false;
  {
    std::lock_guard lock(s.mutex);
    s.running = false;
    if (s.again && !s.cancelled) {
      s.again = false;
      s.queued = true;
      resubmit = true;
    }
  }
  s.cv.notify_all();
  if (resubmit) s.executor->submit([st] { run(st); });
}

void SerialTask::cancel() {
  if (!state_) return;
  State& s = *state_;
  std::unique_lock lock(s.mutex);
  s.cancelled = true;
  s.again = false;
  s.cv.wait(lock, [&] { return !s.running; });
}

}  // namespace rtm
