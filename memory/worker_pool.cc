#include "memory/worker_pool.h"

#include <algorithm>
#include <atomic>

namespace objmem {

struct WorkerPool::Loop {
  const std::function<void(size_t)>* body;
  size_t count;
  std::atomic<size_t> next{0};
  std::atomic<size_t> finished{0};
  std::mutex mutex;
  std::condition_variable done;

  // Runs iterations until none is left to claim.
  void Work() {
    for (size_t i; (i = next.fetch_add(1)) < count;) {
      (*body)(i);
      if (finished.fetch_add(1) + 1 == count) {
        std::lock_guard lock(mutex);
        done.notify_all();
      }
    }
  }
};

WorkerPool& WorkerPool::Shared() {
  static WorkerPool* pool =
      new WorkerPool(std::max(1u, std::thread::hardware_concurrency()) - 1);
  return *pool;
}

WorkerPool::WorkerPool(size_t helpers) {
  for (size_t i = 0; i < helpers; ++i) {
    helpers_.emplace_back([this] { RunHelper(); });
  }
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  posted_.notify_all();
  for (std::thread& helper : helpers_) helper.join();
}

void WorkerPool::ParallelFor(size_t count,
                             const std::function<void(size_t)>& body,
                             size_t serial_below) {
  if (count == 0) return;
  if (count < serial_below || helpers_.empty()) {
    for (size_t i = 0; i < count; ++i) body(i);
    return;
  }
  auto loop = std::make_shared<Loop>();
  loop->body = &body;
  loop->count = count;
  {
    std::lock_guard lock(mutex_);
    loops_.push_back(loop);
  }
  posted_.notify_all();
  loop->Work();
  {
    std::lock_guard lock(mutex_);
    std::erase(loops_, loop);
  }
  std::unique_lock lock(loop->mutex);
  loop->done.wait(lock, [&] { return loop->finished.load() == count; });
}

void WorkerPool::RunHelper() {
  std::unique_lock lock(mutex_);
  while (true) {
    posted_.wait(lock, [this] { return stopping_ || !loops_.empty(); });
    if (stopping_) return;
    std::shared_ptr<Loop> loop = loops_.front();
    lock.unlock();
    loop->Work();
    lock.lock();
    // Nothing is left to claim: no helper needs to see it again.
    std::erase(loops_, loop);
  }
}

}  // namespace objmem
