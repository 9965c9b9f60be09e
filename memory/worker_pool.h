#ifndef OBJMEM_MEMORY_WORKER_POOL_H_
#define OBJMEM_MEMORY_WORKER_POOL_H_

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace objmem {

// A fixed set of helper threads that split a loop's iterations with its
// caller: ParallelFor posts the loop, and the caller and any idle helper
// claim iterations one at a time until none are left. A caller therefore
// never waits for a busy pool; at worst it runs every iteration itself. Used
// to spread a batch's searches, a bulk load's rows and the evaluations'
// views over the cores.
//
// Thread-safe: any number of threads may call ParallelFor at once.
class WorkerPool {
 public:
  // One helper per hardware thread beyond the caller's own.
  static WorkerPool& Shared();

  explicit WorkerPool(size_t helpers);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Calls body(i) for every i in [0, count), each exactly once, on the
  // calling thread and the helpers; returns when all calls have returned.
  // Fewer than `serial_below` iterations (too little work to share) run on
  // the calling thread alone. `body` must not throw.
  void ParallelFor(size_t count, const std::function<void(size_t)>& body,
                   size_t serial_below = 2);

 private:
  struct Loop;
  void RunHelper();

  std::mutex mutex_;
  std::condition_variable posted_;
  std::deque<std::shared_ptr<Loop>> loops_;  // with iterations left to claim
  bool stopping_ = false;
  std::vector<std::thread> helpers_;
};

}  // namespace objmem

#endif  // OBJMEM_MEMORY_WORKER_POOL_H_
