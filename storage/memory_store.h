#ifndef OBJMEM_STORAGE_MEMORY_STORE_H_
#define OBJMEM_STORAGE_MEMORY_STORE_H_

// The storage room: a perceptual memory and its tokens, durable in SQLite
// (the embedded default) or PostgreSQL (shared by replicas). sqlite3.h and
// libpq-fe.h stay in .cc files. It may use the memory room's types only.

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "cloud/point_cloud.h"
#include "memory/instance.h"
#include "storage/audit_trail.h"
#include "storage/review_queue.h"

namespace objmem::storage {

// A position in a memory's change log. Every committed change takes the
// next one, in commit order, so a memory's version is the position of its
// last applied change (0: none).
using MemoryVersion = int64_t;

// A view to store as a new instance (its id is the store's to give; the
// instance's own is ignored).
struct Insertion {
  const Instance* instance = nullptr;
  const PointCloud* cloud = nullptr;  // the view as received
  // Who asked for it: its audit record (AuditAction kTeach or kCorrect from
  // the provenance's event, at the provenance's time) is committed with it.
  // Null for a copy of an instance stored before (Import), which records
  // nothing; the insertions of one commit have one each or none.
  const Requester* requester = nullptr;
  // A reviewer's Confirm or Correct that this view answers: the entry is
  // marked answered (with the instance's id) in the same transaction, and
  // the commit fails with FailedPrecondition, storing nothing, when it is
  // no longer pending. Null for every other view.
  const ReviewAnswer* answers = nullptr;
};

// What CommitInserts says when an Insertion::answers entry is not pending.
absl::Status ReviewAnsweredMeanwhile(const ReviewAnswer& answer);

// One change of the log, as a replica applies it.
struct LoggedChange {
  enum class Kind { kInsert = 0, kDelete = 1, kForget = 2 };
  MemoryVersion version = 0;
  Kind kind = Kind::kInsert;
  // kInsert: the instance, or nullopt when a later change removed it again
  // (that change follows in the log) or when this replica committed it
  // (see replica_id and ReadLog: it applied its own change at once).
  std::optional<Instance> inserted;
  // kDelete, kForget: the instances it removed.
  std::vector<InstanceId> removed;
};

// A read of the change log (see MemoryStore::ReadLog).
struct LogRead {
  MemoryVersion after = 0;
  int limit = 0;
  bool with_own_instances = false;
};

// What CommitInserts stored: the id of each insertion, in order, and the
// log position of the last (the i-th of n took position last - n + 1 + i);
// with a LogRead, the log as it read once the commit was durable (nullopt
// when that read failed: the commit stands all the same).
struct Inserted {
  std::vector<InstanceId> ids;
  MemoryVersion last = 0;
  std::optional<std::vector<LoggedChange>> log;
};

// What a delete or forget removed, at its position of the log.
struct Removal {
  MemoryVersion version = 0;
  std::vector<InstanceId> removed;
};

// The audit records both backends commit with their changes, made here
// once. The insertions' (given the ids they take): one each, kTeach or
// kCorrect from its provenance's event, at its provenance's time; none for
// an import (no requester); InvalidArgument when only some have one.
absl::StatusOr<std::vector<AuditRecord>> InsertionAudits(
    std::span<const Insertion> insertions, std::span<const InstanceId> ids,
    const std::string& replica_id);
// A removal's, now: a delete's (kind kDelete: its instance) or a forget's,
// with the category removed from and how many.
AuditRecord RemovalAudit(LoggedChange::Kind kind, const Removal& removal,
                         std::string label, const Requester& requester,
                         const std::string& replica_id);
// A re-description's of `views` instances, now.
AuditRecord RedescribeAudit(size_t views, const Requester& requester,
                            const std::string& replica_id);

// Summary of a stored instance for listings.
struct InstanceRecord {
  InstanceId id = 0;
  std::string label;
  Provenance provenance;
  int64_t point_count = 0;
};

struct InstanceFilter {
  std::string category;  // empty: any
  std::string robot_id;  // empty: any
  InstanceId id = 0;     // 0: any
};

// The durable home of one perceptual memory: every instance with its
// description, provenance and raw cloud, the memory's configuration, and
// the change log that keeps replicas of it in step. Two implementations:
// SqliteMemoryStore and PostgresMemoryStore; the server does not know
// which one it has.
//
// Durability: a Commit returns only once the change is durable, so an
// acknowledged change survives a process kill or power loss. Concurrent
// inserts are meant to be batched by the caller into one Commit (group
// commit): the flush is the cost, not the rows.
//
// Thread-safety: the Commit*, Load*, ReadLog, SetConfiguration and
// UpdateViews calls must come from one writer thread at a time;
// WaitForChange from one other thread; List and Cloud from any thread.
class MemoryStore {
 public:
  virtual ~MemoryStore() = default;

  // Where the memory lives, for messages: a file path, or the database's
  // URI without its password.
  virtual const std::string& location() const = 0;

  struct BackupSummary {
    int64_t instance_count = 0;
    int64_t bytes = 0;
  };
  // Writes a consistent copy of the memory to the file `destination` on
  // the server's machine. InvalidArgument for a relative path or the
  // database itself, NotFound when the folder is missing, AlreadyExists when
  // the file exists; Unimplemented where the database has its own tools.
  virtual absl::StatusOr<BackupSummary> Backup(
      const std::string& destination) const = 0;

  // The configuration the memory was built with, or nullopt for a new one.
  virtual absl::StatusOr<std::optional<std::string>> Configuration() = 0;
  virtual absl::Status SetConfiguration(const std::string& configuration) = 0;

  // Stores the views in one durable transaction, all or none, giving each a
  // new id (never one used before, even by a deleted instance) and its own
  // position of the log, in order. Returns the ids and the last position.
  // ResourceExhausted when the disk or quota is full; Unavailable when the
  // database cannot be reached. With `then_read`, reads the log once the
  // commit is durable, in the same round trip where the store has them.
  virtual absl::StatusOr<Inserted> CommitInserts(
      std::span<const Insertion> insertions,
      std::optional<LogRead> then_read = std::nullopt) = 0;
  // NotFound when there is no such instance. Each removal commits its
  // audit record (kDelete, kForget) for `requester`.
  virtual absl::StatusOr<Removal> CommitDelete(InstanceId id,
                                               const Requester& requester) = 0;
  // Removes every instance of the category; NotFound when it has none.
  virtual absl::StatusOr<Removal> CommitForget(const std::string& label,
                                               const Requester& requester) = 0;

  // Visits every instance (description and provenance, no cloud) in no
  // particular order, on the calling thread, all as of one version, which
  // it returns; stops at the first error `visit` returns.
  virtual absl::StatusOr<MemoryVersion> LoadInstances(
      const std::function<absl::Status(Instance)>& visit) = 0;

  // Visits every instance's raw cloud, for re-description.
  virtual absl::Status LoadClouds(
      const std::function<absl::Status(InstanceId, PointCloud)>& visit) = 0;

  // Replaces descriptions and the configuration in one transaction, with
  // its audit record (kRedescribe) for `requester`.
  virtual absl::Status UpdateViews(
      std::span<const std::pair<InstanceId, ObjectView>> views,
      const std::string& configuration, const Requester& requester) = 0;

  // The changes after version read.after, in order, at most read.limit.
  // Never skips one: a change is returned only once every change before it
  // is. This replica's own inserts come without their instance unless
  // read.with_own_instances (for after a commit whose outcome it could not
  // learn: it may have committed without being applied here).
  virtual absl::StatusOr<std::vector<LoggedChange>> ReadLog(
      const LogRead& read) = 0;

  // Returns once another process may have committed a change, or after
  // `timeout`; true when it was woken. Unavailable while the database
  // cannot be reached.
  virtual absl::StatusOr<bool> WaitForChange(
      std::chrono::milliseconds timeout) = 0;

  // The replica this store commits for, fixed when it was opened ("" for a
  // tool that is no replica): the origin of its changes in the log, and
  // what its commits' notifications say. From any thread.
  virtual const std::string& replica_id() const = 0;

  // The replicas serving this memory and the address each is reached at,
  // so a Correct by recognition id can go to the replica that holds the
  // recognition: registers this store's replica at `address`. From any
  // thread.
  virtual absl::Status RegisterReplica(const std::string& address) = 0;
  // NotFound for a replica that never registered here.
  virtual absl::StatusOr<std::string> ReplicaAddress(
      const std::string& replica_id) = 0;

  // Instances with id > after_id matching the filter, at most `limit`, in id
  // order.
  virtual absl::StatusOr<std::vector<InstanceRecord>> List(
      const InstanceFilter& filter, InstanceId after_id, int limit) = 0;

  // One instance's listing row; NotFound when there is no such instance.
  absl::StatusOr<InstanceRecord> Record(InstanceId id);

  // The view an instance was stored from, as received; NotFound when there
  // is no such instance.
  virtual absl::StatusOr<PointCloud> Cloud(InstanceId id) = 0;

  // Leaves the store tidy at shutdown (SQLite: moves the WAL into the
  // file).
  virtual absl::Status Close() = 0;
};

}  // namespace objmem::storage

#endif  // OBJMEM_STORAGE_MEMORY_STORE_H_
