#ifndef OBJMEM_SERVER_FAIR_QUEUE_H_
#define OBJMEM_SERVER_FAIR_QUEUE_H_

#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <unordered_map>

namespace objmem::server {

// Fair queuing of the calls that describe or search, between robots: at
// most `slots` run at once; beyond, each robot's wait in a queue of its own,
// and a freed slot goes to the robots with waiting work in turn, one call each,
// so a robot's backlog waits behind its own calls, not in front of other
// robots'. (A call's robot is admitted first, RobotAdmission, which bounds how
// many it may have waiting.)
//
// Thread-safe. `post` runs a waiting call once its slot is free (on
// another thread: the describing executor), so Done never runs a call on
// its caller's stack.
class FairQueue {
 public:
  using Task = std::function<void()>;

  FairQueue(size_t slots, std::function<void(Task)> post)
      : slots_(slots), post_(std::move(post)) {}
  FairQueue(const FairQueue&) = delete;
  FairQueue& operator=(const FairQueue&) = delete;

  // Runs `start` now, on this thread, when a slot is free; else queues it
  // under `robot`. Each started call must end with one Done.
  void Run(const std::string& robot, Task start);
  // A started call has ended: its slot goes to the next robot in turn.
  void Done();

  size_t slots() const { return slots_; }
  size_t waiting() const;
  // objmem_fair_queue_waiting and objmem_fair_queue_slots (gauges).
  std::string Render() const;

 private:
  const size_t slots_;
  const std::function<void(Task)> post_;
  mutable std::mutex mutex_;
  size_t running_ = 0;
  size_t waiting_ = 0;
  // The robots with waiting calls, in turn, and each one's calls in order.
  std::deque<std::string> turns_;
  std::unordered_map<std::string, std::deque<Task>> queued_;
};

}  // namespace objmem::server

#endif  // OBJMEM_SERVER_FAIR_QUEUE_H_
