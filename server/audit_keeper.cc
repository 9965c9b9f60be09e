#include "server/audit_keeper.h"

#include <spdlog/spdlog.h>

#include <string>
#include <utility>

#include "memory/instance.h"

namespace objmem::server {

AuditKeeper::AuditKeeper(storage::AuditTrail& trail, AuditOptions options,
                         std::function<Clock::time_point()> now)
    : trail_(trail),
      options_(options),
      now_(std::move(now)),
      thread_([this] { Run(); }) {}

AuditKeeper::~AuditKeeper() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  stop_.notify_all();
  thread_.join();
}

absl::StatusOr<int64_t> AuditKeeper::RemoveExpired() {
  if (options_.retention.count() == 0) return 0;
  const int64_t cutoff = UnixMicros(now_() - options_.retention);
  int64_t total = 0;
  while (true) {
    absl::StatusOr<int64_t> removed =
        trail_.RemoveBefore(cutoff, kAuditRemovalStep);
    if (!removed.ok()) return removed.status();
    total += *removed;
    if (*removed < kAuditRemovalStep) return total;
  }
}

void AuditKeeper::Run() {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    lock.unlock();
    if (absl::StatusOr<int64_t> removed = RemoveExpired(); !removed.ok()) {
      spdlog::warn("the audit trail's old records were not removed: {}",
                   std::string(removed.status().message()));
    } else if (*removed > 0) {
      spdlog::info("removed {} audit records past the retention", *removed);
    }
    lock.lock();
    stop_.wait_for(lock, options_.removal_interval,
                   [this] { return stopping_; });
  }
}

}  // namespace objmem::server
