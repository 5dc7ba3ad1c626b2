// The thread pool and the chart-parallel loop (runtime/executor.h).
#include "rt_mesh/runtime/executor.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <memory>

namespace rtm {

ThreadPool::ThreadPool(std::size_t threads) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads_.reserve(threads);
  for (std::size_t i = 0; i < threads; ++i) threads_.emplace_back([this] { run(); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void ThreadPool::submit(std::function<void()> job) {
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(std::move(job));
  }
  cv_.notify_one();
}

void ThreadPool::run() {
  for (;;) {
    std::function<void()> job;
    {
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [&] { return stop_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping, nothing left
      job = std::move(queue_.front());
      queue_.pop_front();
    }
    job();
  }
}

namespace {

/// What the threads of one parallel_for share. Owned jointly (shared_ptr):
/// a helper job the executor starts late finds the work done and leaves.
struct Loop {
  std::size_t n = 0, chunk = 1;
  const std::function<void(std::size_t)>* body = nullptr;
  std::atomic<std::size_t> next{0};  // first index not claimed
  std::mutex mutex;
  std::condition_variable cv;
  std::size_t done = 0;  // indices finished (under mutex)
  std::exception_ptr error;

  /// Claims and runs chunks until none is left.
  void work() {
    for (;;) {
      const std::size_t begin = next.fetch_add(chunk);
      if (begin >= n) return;
      const std::size_t end = std::min(n, begin + chunk);
      std::exception_ptr e;
      try {
        for (std::size_t i = begin; i < end; ++i) (*body)(i);
      } catch (...) {
        e = std::current_exception();
      }
      std::lock_guard lock(mutex);
      if (e && !error) error = e;
      done += end - begin;
      if (done == n) cv.notify_all();
    }
  }
};

}  // namespace

void parallel_for(Executor* executor, std::size_t n, const std::function<void(std::size_t)>& body,
                  std::size_t grain) {
  if (n == 0) return;
  const std::size_t threads = executor ? executor->concurrency() : 1;
  if (threads <= 1 || n == 1) {
    for (std::size_t i = 0; i < n; ++i) body(i);
    return;
  }
  auto loop = std::make_shared<Loop>();
  loop->n = n;
  loop->chunk = grain ? grain : std::max<std::size_t>(1, n / (4 * threads));  // a few chunks per thread: balance
  loop->body = &body;
  // Helpers: at most one per other thread, and no more than there are chunks.
  const std::size_t chunks = (n + loop->chunk - 1) / loop->chunk;
  const std::size_t helpers = std::min(threads - 1, chunks - 1);
  for (std::size_t h = 0; h < helpers; ++h)
    executor->submit([loop] {
      // `body` is only touched while a chunk is unclaimed, i.e. before the
      // caller has returned: work() claims nothing once next >= n.
      loop->work();
    });
  loop->work();
  std::unique_lock lock(loop->mutex);
  loop->cv.wait(lock, [&] { return loop->done == loop->n; });
  if (loop->error) std::rethrow_exception(loop->error);
}

}  // namespace rtm
