#include "server/fair_queue.h"

#include <utility>

#include "absl/strings/str_cat.h"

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

std::string FairQueue::Render() const {
  return absl::StrCat(
      "# HELP objmem_fair_queue_waiting Calls waiting their robot's turn for "
      "a describing or searching slot.\n"
      "# TYPE objmem_fair_queue_waiting gauge\n"
      "objmem_fair_queue_waiting ",
      waiting(),
      "\n"
      "# HELP objmem_fair_queue_slots Calls that may describe or search at "
      "once (--recognition-slots).\n"
      "# TYPE objmem_fair_queue_slots gauge\n"
      "objmem_fair_queue_slots ",
      slots_, "\n");
}

}  // namespace objmem::server
