#include "storage/audit_trail.h"

#include "absl/strings/str_cat.h"

namespace objmem::storage {

Requester LocalOperator() { return {"objmem-server", ""}; }

std::string_view AuditActionName(AuditAction action) {
  switch (action) {
    case AuditAction::kTeach:
      return "teach";
    case AuditAction::kCorrect:
      return "correct";
    case AuditAction::kDelete:
      return "delete";
    case AuditAction::kForget:
      return "forget";
    case AuditAction::kAddToken:
      return "add-token";
    case AuditAction::kRevokeToken:
      return "revoke-token";
    case AuditAction::kRedescribe:
      return "redescribe";
  }
  return "unknown";
}

std::optional<AuditAction> AuditActionOf(int64_t code) {
  if (code < 0 || code > static_cast<int64_t>(AuditAction::kRedescribe)) {
    return std::nullopt;
  }
  return static_cast<AuditAction>(code);
}

absl::StatusOr<std::vector<AuditRecord>> AuditTrail::Find(
    const AuditQuery& query) {
  if (query.limit < 1 || query.limit > kMaxAuditLimit) {
    return absl::InvalidArgumentError(absl::StrCat(
        "limit is ", query.limit, "; it must be 1 to ", kMaxAuditLimit));
  }
  if (query.since_unix_micros < 0) {
    return absl::InvalidArgumentError(absl::StrCat("since_unix_micros is ",
                                                   query.since_unix_micros,
                                                   "; it must be 0 or more"));
  }
  if (query.before_id < 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "before_id is ", query.before_id, "; it must be 0 or more"));
  }
  std::lock_guard lock(mutex_);
  return Select(query);
}

absl::StatusOr<int64_t> AuditTrail::RemoveBefore(int64_t cutoff_unix_micros,
                                                 int limit) {
  std::lock_guard lock(mutex_);
  return DeleteBefore(cutoff_unix_micros, limit);
}

}  // namespace objmem::storage
