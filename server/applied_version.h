#ifndef OBJMEM_SERVER_APPLIED_VERSION_H_
#define OBJMEM_SERVER_APPLIED_VERSION_H_

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <mutex>
#include <thread>

#include "absl/status/status.h"
#include "storage/memory_store.h"

namespace objmem::server {

// The memory version this replica has applied, and the calls waiting for a
// version it has not applied yet (read-your-writes across replicas: a
// robot's read names the version of its last write).
//
// Thread-safe. A waiter's callback runs on this object's own thread (once
// the version is applied, or at its deadline), or at once inside
// WhenApplied when nothing needs waiting for; never on the thread that
// calls Advance, so the write pipeline never runs a read's work. Callbacks
// run one at a time: they may do a short computation (a GOOD description)
// but must not block.
class AppliedVersion {
 public:
  using Done = std::function<void(absl::Status)>;

  AppliedVersion();
  // Fails every waiter with Unavailable.
  ~AppliedVersion();
  AppliedVersion(const AppliedVersion&) = delete;
  AppliedVersion& operator=(const AppliedVersion&) = delete;

  storage::MemoryVersion applied() const { return applied_.load(); }
  // The newest version this replica knows to exist in the log.
  storage::MemoryVersion known_head() const { return known_head_.load(); }

  // Moves the applied version forward (never back) and wakes the waiters it
  // satisfies; returns without running any of them.
  void Advance(storage::MemoryVersion applied);
  void SawHead(storage::MemoryVersion head);

  // done(OK) once `version` is applied; done(Unavailable "replica behind:
  // applied A, requested B") when `deadline` comes first.
  void WhenApplied(storage::MemoryVersion version,
                   std::chrono::steady_clock::time_point deadline, Done done);

 private:
  struct Waiter {
    storage::MemoryVersion version;
    Done done;
  };
  // The waiters' thread: runs each waiter once applied or expired.
  void Run();

  std::atomic<storage::MemoryVersion> applied_{0};
  std::atomic<storage::MemoryVersion> known_head_{0};
  std::mutex mutex_;
  std::condition_variable wake_;
  std::multimap<std::chrono::steady_clock::time_point, Waiter> waiters_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace objmem::server

#endif  // OBJMEM_SERVER_APPLIED_VERSION_H_
