#ifndef OBJMEM_SERVER_AUDIT_KEEPER_H_
#define OBJMEM_SERVER_AUDIT_KEEPER_H_

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

#include "absl/status/statusor.h"
#include "storage/audit_trail.h"

namespace objmem::server {

// How long the audit trail keeps a record (server flag).
struct AuditOptions {
  // A year: "who deleted this last quarter" has an answer, and a record
  // (about 150 bytes) is well under 1 % of the instance it audits (its
  // 24 KB cloud). Zero keeps every record.
  std::chrono::hours retention{24 * 365};
  // How often the records past the retention are removed.
  std::chrono::minutes removal_interval{60};
};

// Records past the retention are removed this many to a transaction, so a
// removal never holds the table for long.
inline constexpr int kAuditRemovalStep = 500;

// The audit trail's retention: the stores write its records
// (storage::AuditRecord) and ListAudit reads them from the trail; this ages
// them out, at start and every removal_interval on a thread of its own, in
// steps of kAuditRemovalStep. A removal that fails is logged and tried again at
// the next interval.
//
// Thread-safe.
class AuditKeeper {
 public:
  using Clock = std::chrono::system_clock;

  // Starts the removing thread; `trail` must outlive the keeper.
  AuditKeeper(storage::AuditTrail& trail, AuditOptions options,
              std::function<Clock::time_point()> now = Clock::now);
  ~AuditKeeper();
  AuditKeeper(const AuditKeeper&) = delete;
  AuditKeeper& operator=(const AuditKeeper&) = delete;

  // Removes every record past the retention now; how many.
  absl::StatusOr<int64_t> RemoveExpired();

 private:
  void Run();

  storage::AuditTrail& trail_;
  const AuditOptions options_;
  const std::function<Clock::time_point()> now_;
  std::mutex mutex_;
  std::condition_variable stop_;
  bool stopping_ = false;
  std::thread thread_;  // last: starts once the rest is built
};

}  // namespace objmem::server

#endif  // OBJMEM_SERVER_AUDIT_KEEPER_H_
