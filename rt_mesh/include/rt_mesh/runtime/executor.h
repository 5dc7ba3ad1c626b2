// rt_mesh/runtime/executor.h — where rebuild work runs (docs/DESIGN.md
// "Runtime and threading"): a small executor interface a host engine
// implements on its own job system, a thread pool that implements it by
// default, and the chart-parallel loop the rebuilders use.
//
// Jobs are short CPU tasks (one chart's triangulation, one instance's
// rebuild); they never block on other jobs, so any executor that eventually
// runs what it was given is enough, including one with a single thread.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace rtm {

/// Runs jobs somewhere, soon. Implement it on a host engine's job system (its
/// submit must not run the job inline on the caller's stack if the caller
/// holds locks; rtmesh calls submit() holding none). Any thread.
class Executor {
 public:
  virtual ~Executor() = default;
  /// Queues `job`. It must run exactly once, on any thread.
  virtual void submit(std::function<void()> job) = 0;
  /// How many jobs can run at once (the number of worker threads); >= 1.
  virtual std::size_t concurrency() const = 0;
};

/// A fixed pool of worker threads with one FIFO queue: jobs run in the order
/// they were submitted, so no submitter starves. Destruction runs what is
/// queued, then joins. Any thread may submit.
class ThreadPool final : public Executor {
 public:
  /// `threads` = 0: std::thread::hardware_concurrency() (at least 1).
  explicit ThreadPool(std::size_t threads = 0);
  ~ThreadPool() override;
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  void submit(std::function<void()> job) override;
  std::size_t concurrency() const override { return threads_.size(); }

 private:
  void run();
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> queue_;
  bool stop_ = false;
  std::vector<std::thread> threads_;
};

/// Calls body(i) for every i in [0, n), spread over `executor` (null: on the
/// calling thread only) in chunks that threads claim from a shared counter;
/// the calling thread claims chunks too and returns when all are done. The
/// first exception a body throws is rethrown here (the others are dropped).
/// Safe to nest (a body may call parallel_for): a waiting caller only waits
/// for chunks that other threads are running. Any thread. `grain`: indices
/// per chunk (0: about four chunks per thread; 1 for heavy items of uneven
/// cost, such as charts sorted largest first).
void parallel_for(Executor* executor, std::size_t n, const std::function<void(std::size_t)>& body,
                  std::size_t grain = 0);

}  // namespace rtm
