#include "server/fair_queue.h"

#include <utility>

namespace objmem::server {

void FairQueue::Run(const std::string& robot, Task start) {
  {
    std::lock_guard lock(mutex_);
    if (running_ >= slots_) {
      std::deque<Task>& mine = queued_[robot];
      if (mine.empty()) turns_.push_back(robot);
      mine.push_back(std::move(start));
      ++waiting_;
      return;
    }
    ++running_;
  }
  start();
}

void FairQueue::Done() {
  Task next;
  {
    std::lock_guard lock(mutex_);
    if (turns_.empty()) {
      --running_;
      return;
    }
    // The slot passes on: running_ stays as it is.
    const std::string robot = std::move(turns_.front());
    turns_.pop_front();
    auto it = queued_.find(robot);
    next = std::move(it->second.front());
    it->second.pop_front();
    if (it->second.empty()) {
      queued_.erase(it);
    } else {
      turns_.push_back(robot);
    }
    --waiting_;
  }
  post_(std::move(next));
}

size_t FairQueue::waiting() const {
  std::lock_guard lock(mutex_);
  return waiting_;
}

}  // namespace objmem::server
