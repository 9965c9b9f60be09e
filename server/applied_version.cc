#include "server/applied_version.h"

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

AppliedVersion::AppliedVersion() : timer_([this] { RunTimer(); }) {}

AppliedVersion::~AppliedVersion() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    wake_.notify_all();
  }
  timer_.join();
}

void AppliedVersion::SawHead(storage::MemoryVersion head) {
  storage::MemoryVersion known = known_head_.load();
  while (head > known && !known_head_.compare_exchange_weak(known, head)) {
  }
}

void AppliedVersion::Advance(storage::MemoryVersion applied) {
  SawHead(applied);
  std::vector<Done> ready;
  {
    std::lock_guard lock(mutex_);
    if (applied <= applied_.load()) return;
    applied_.store(applied);
    for (auto it = waiters_.begin(); it != waiters_.end();) {
      if (it->second.version <= applied) {
        ready.push_back(std::move(it->second.done));
        it = waiters_.erase(it);
      } else {
        ++it;
      }
    }
  }
  for (Done& done : ready) done(absl::OkStatus());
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

void AppliedVersion::RunTimer() {
  std::unique_lock lock(mutex_);
  while (true) {
    if (stopping_) break;
    if (waiters_.empty()) {
      wake_.wait(lock);
      continue;
    }
    const auto deadline = waiters_.begin()->first;
    if (wake_.wait_until(lock, deadline) != std::cv_status::timeout) continue;
    std::vector<Waiter> expired;
    const auto now = std::chrono::steady_clock::now();
    while (!waiters_.empty() && waiters_.begin()->first <= now) {
      expired.push_back(std::move(waiters_.begin()->second));
      waiters_.erase(waiters_.begin());
    }
    lock.unlock();
    for (Waiter& waiter : expired) {
      waiter.done(Behind(applied_.load(), waiter.version));
    }
    lock.lock();
  }
  std::multimap<std::chrono::steady_clock::time_point, Waiter> left;
  left.swap(waiters_);
  lock.unlock();
  for (auto& [deadline, waiter] : left) {
    waiter.done(Behind(applied_.load(), waiter.version));
  }
}

}  // namespace objmem::server
