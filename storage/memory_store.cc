#include "storage/memory_store.h"

#include "absl/strings/str_cat.h"

namespace objmem::storage {

absl::StatusOr<InstanceRecord> MemoryStore::Record(InstanceId id) {
  InstanceFilter filter;
  filter.id = id;
  absl::StatusOr<std::vector<InstanceRecord>> records = List(filter, 0, 1);
  if (!records.ok()) return records.status();
  if (records->empty()) {
    return absl::NotFoundError(
        absl::StrCat("instance ", id, " does not exist"));
  }
  return std::move(records->front());
}

absl::StatusOr<std::vector<AuditRecord>> InsertionAudits(
    std::span<const Insertion> insertions, std::span<const InstanceId> ids,
    const std::string& replica_id) {
  std::vector<AuditRecord> audits;
  for (size_t i = 0; i < insertions.size(); ++i) {
    if (insertions[i].requester == nullptr) continue;
    const Instance& instance = *insertions[i].instance;
    const bool corrected = instance.provenance.event == LearningEvent::kCorrect;
    audits.push_back(
        {.unix_micros = instance.provenance.unix_micros,
         .requester = *insertions[i].requester,
         .replica_id = replica_id,
         .action = corrected ? AuditAction::kCorrect : AuditAction::kTeach,
         .count = 1,
         .target = instance.label,
         .instance_id = ids[i]});
  }
  if (!audits.empty() && audits.size() != insertions.size()) {
    return absl::InvalidArgumentError(
        "the insertions of one commit have a requester each or none");
  }
  return audits;
}

AuditRecord RemovalAudit(LoggedChange::Kind kind, const Removal& removal,
                         std::string label, const Requester& requester,
                         const std::string& replica_id) {
  const bool deleted = kind == LoggedChange::Kind::kDelete;
  return {.unix_micros = UnixMicros(),
          .requester = requester,
          .replica_id = replica_id,
          .action = deleted ? AuditAction::kDelete : AuditAction::kForget,
          .count = static_cast<int64_t>(removal.removed.size()),
          .target = std::move(label),
          .instance_id = deleted ? removal.removed.front() : 0};
}

AuditRecord RedescribeAudit(size_t views, const Requester& requester,
                            const std::string& replica_id) {
  return {.unix_micros = UnixMicros(),
          .requester = requester,
          .replica_id = replica_id,
          .action = AuditAction::kRedescribe,
          .count = static_cast<int64_t>(views)};
}

absl::Status ReviewAnsweredMeanwhile(const ReviewAnswer& answer) {
  return absl::FailedPreconditionError(
      absl::StrCat("review entry ", answer.entry_id,
                   " is no longer pending; nothing was stored"));
}

}  // namespace objmem::storage
