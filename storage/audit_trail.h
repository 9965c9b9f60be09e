#ifndef OBJMEM_STORAGE_AUDIT_TRAIL_H_
#define OBJMEM_STORAGE_AUDIT_TRAIL_H_

#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "memory/instance.h"

namespace objmem::storage {

// Who asked for a change: the robot a call speaks for and the token it
// came with.
struct Requester {
  std::string robot_id;
  // The first 12 hex digits of its token's SHA-256
  // (TokenRecord::sha256_prefix); "" for a call that needs no token.
  std::string token_id;
};

// What the server's own tools at its machine record (`objmem-server token`,
// a re-description at start): no call asked for their changes.
Requester LocalOperator();

enum class AuditAction {
  kTeach = 0,
  kCorrect = 1,
  kDelete = 2,
  kForget = 3,
  kAddToken = 4,
  kRevokeToken = 5,
  kRedescribe = 6,
};
// "teach", "correct", "delete", "forget", "add-token", "revoke-token",
// "redescribe": how the trail shows them.
std::string_view AuditActionName(AuditAction action);
// The action a stored code names; nullopt for a code out of range (a
// corrupt row).
std::optional<AuditAction> AuditActionOf(int64_t code);

// One change of a memory or of its tokens. Each is recorded by the store in
// the transaction of the change itself, so a change whose record cannot be
// stored is not made (and never acknowledged).
struct AuditRecord {
  // Its place in the trail, rising (the store gives it; SQLite may give an
  // id again only once every record has aged out).
  int64_t id = 0;
  int64_t unix_micros = 0;
  Requester requester = {};
  std::string replica_id = "";  // the replica that committed it ("" for a tool)
  AuditAction action = AuditAction::kTeach;
  // How many instances were stored, removed or re-described, or tokens
  // added or revoked.
  int64_t count = 0;
  // The category taught, corrected to, forgotten or deleted from; the robot
  // whose token was added or revoked; "" for a re-description.
  std::string target = "";
  // kTeach, kCorrect, kDelete: the instance stored or removed.
  InstanceId instance_id = 0;
  std::string role = "";  // kAddToken: the new token's role
  // The memory's version once the change was made (its position in the
  // change log, MemoryStore::ReadLog; for a token change, the memory's
  // version at the time).
  int64_t memory_version = 0;
};

// Which records AuditTrail::Find answers.
struct AuditQuery {
  std::string robot_id = "";      // "": every robot's
  int64_t since_unix_micros = 0;  // made at or after
  int64_t before_id = 0;          // with an id below it (0: any), to page
  int limit = 100;                // 1 to kMaxAuditLimit
};
inline constexpr int kMaxAuditLimit = 1000;

// The audit trail of one memory, in its database (table audit): the
// fleet's, when the database is PostgreSQL. The stores write it (see
// AuditRecord); this class reads it and ages it out.
//
// Thread-safe: calls are serialized on the trail's own connection. Errors
// are the backend's (Unavailable for a database that does not answer).
class AuditTrail {
 public:
  virtual ~AuditTrail() = default;
  AuditTrail(const AuditTrail&) = delete;
  AuditTrail& operator=(const AuditTrail&) = delete;

  // The matching records, newest (highest id) first, at most query.limit;
  // InvalidArgument naming the field for a limit out of range or a negative
  // time or id.
  absl::StatusOr<std::vector<AuditRecord>> Find(const AuditQuery& query);
  // Removes at most `limit` records made before `cutoff` (oldest first), in
  // one short transaction, and says how many: a caller removes many in
  // steps, with other writes between them.
  absl::StatusOr<int64_t> RemoveBefore(int64_t cutoff_unix_micros, int limit);

 protected:
  AuditTrail() = default;

  // The backend's parts; called with the trail's mutex held.
  virtual absl::StatusOr<std::vector<AuditRecord>> Select(
      const AuditQuery& query) = 0;
  virtual absl::StatusOr<int64_t> DeleteBefore(int64_t cutoff_unix_micros,
                                               int limit) = 0;

 private:
  std::mutex mutex_;
};

}  // namespace objmem::storage

#endif  // OBJMEM_STORAGE_AUDIT_TRAIL_H_
