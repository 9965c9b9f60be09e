#include "server/applied_version.h"

#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"

namespace objmem::server {
namespace {

absl::Status Behind(storage::MemoryVersion applied,
                    storage::MemoryVersion requested) {
  return absl::UnavailableError(absl::StrCat(
      "replica behind: applied ", applied, ", requested ", requested));
}

}  // namespace

AppliedVersion::AppliedVersion() : thread_([this] { Run(); }) {}

AppliedVersion::~AppliedVersion() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    wake_.notify_all();
  }
  thread_.join();
}

void AppliedVersion::SawHead(storage::MemoryVersion head) {
  storage::MemoryVersion known = known_head_.load();
  while (head > known && !known_head_.compare_exchange_weak(known, head)) {
  }
}

void AppliedVersion::Advance(storage::MemoryVersion applied) {
  SawHead(applied);
  std::lock_guard lock(mutex_);
  if (applied <= applied_.load()) return;
  applied_.store(applied);
  if (!waiters_.empty()) wake_.notify_all();
}

void AppliedVersion::WhenApplied(storage::MemoryVersion version,
                                 std::chrono::steady_clock::time_point deadline,
                                 Done done) {
  {
    std::lock_guard lock(mutex_);
    if (version > applied_.load() && !stopping_) {
      waiters_.emplace(deadline, Waiter{version, std::move(done)});
      wake_.notify_all();
      return;
    }
  }
  done(version <= applied_.load() ? absl::OkStatus()
                                  : Behind(applied_.load(), version));
}

void AppliedVersion::Run() {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    // The waiters whose version is applied, or whose deadline passed.
    std::vector<std::pair<Waiter, absl::Status>> ready;
    const storage::MemoryVersion applied = applied_.load();
    const auto now = std::chrono::steady_clock::now();
    for (auto it = waiters_.begin(); it != waiters_.end();) {
      if (it->second.version <= applied) {
        ready.emplace_back(std::move(it->second), absl::OkStatus());
      } else if (it->first <= now) {
        ready.emplace_back(std::move(it->second),
                           Behind(applied, it->second.version));
      } else {
        ++it;
        continue;
      }
      it = waiters_.erase(it);
    }
    if (!ready.empty()) {
      lock.unlock();
      for (auto& [waiter, status] : ready) waiter.done(status);
      lock.lock();
      continue;
    }
    // Woken by Advance, a new waiter, the stop, or the earliest deadline.
    if (waiters_.empty()) {
      wake_.wait(lock);
    } else {
      wake_.wait_until(lock, waiters_.begin()->first);
    }
  }
  std::multimap<std::chrono::steady_clock::time_point, Waiter> left;
  left.swap(waiters_);
  lock.unlock();
  for (auto& [deadline, waiter] : left) {
    waiter.done(Behind(applied_.load(), waiter.version));
  }
}

}  // namespace objmem::server
