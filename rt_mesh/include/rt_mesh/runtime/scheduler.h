// rt_mesh/runtime/scheduler.h — one scheduler for the rebuilds of every RT
// mesh instance (docs/DESIGN.md "Runtime and threading").
//
// The application owns a RebuildScheduler and hands it to its instances. It
// runs their work on an Executor: by default its own ThreadPool (sized to the
// hardware), or a host engine's job system through the Executor interface
// (runtime/executor.h). No instance owns a thread: 200 instances share the
// pool's threads.
//
// Each client (an instance) holds one SerialTask: kick() asks for the task's
// function to run soon; kicks while it is queued or running coalesce into at
// most one more run, so a task never runs on two threads at once and never
// has more than one job in the executor's queue. The pool's queue is FIFO, so
// no task starves: a kicked task runs after at most the jobs queued before it.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <functional>
#include <memory>
#include <mutex>

#include "rt_mesh/runtime/executor.h"

namespace rtm {

class RebuildScheduler {
 public:
  /// Its own pool of `threads` workers (0: the hardware's concurrency).
  explicit RebuildScheduler(std::size_t threads = 0);
  /// Runs on `executor` (a host job system); it must outlive the scheduler
  /// and every job it was given.
  explicit RebuildScheduler(Executor& executor);
  /// Every SerialTask of this scheduler must be gone (cancelled) first. Owner.
  ~RebuildScheduler();
  RebuildScheduler(const RebuildScheduler&) = delete;
  RebuildScheduler& operator=(const RebuildScheduler&) = delete;

  /// Where jobs run (also the executor the rebuilds' chart loops use).
  Executor& executor() { return *executor_; }
  /// A process-wide scheduler on a pool of hardware-concurrency threads,
  /// created on first use and never destroyed: for instances created without
  /// one. Any thread.
  static RebuildScheduler& shared();

 private:
  std::unique_ptr<ThreadPool> own_;
  Executor* executor_;
};

/// A function that runs on a scheduler's executor when kicked, never on two
/// threads at once. Threading: kick() from any thread; cancel() (and the
/// destructor) from the owner, not from inside the function.
class SerialTask {
 public:
  SerialTask(RebuildScheduler& scheduler, std::function<void()> fn);
  /// cancel().
  ~SerialTask();
  SerialTask(const SerialTask&) = delete;
  SerialTask& operator=(const SerialTask&) = delete;

  /// Runs the function soon: queues it, or if it is queued already nothing,
  /// or if it is running, once more after it returns. No-op once cancelled.
  void kick();
  /// No run starts after this; waits for a running one to return. A job
  /// still in the executor's queue finds the task cancelled and does nothing.
  void cancel();

 private:
  struct State;
  static void run(const std::shared_ptr<State>& s);
  std::shared_ptr<State> state_;
};

}  // namespace rtm
