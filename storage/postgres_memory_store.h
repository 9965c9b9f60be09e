#ifndef OBJMEM_STORAGE_POSTGRES_MEMORY_STORE_H_
#define OBJMEM_STORAGE_POSTGRES_MEMORY_STORE_H_

#include <chrono>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "storage/memory_store.h"
#include "storage/postgres_connection.h"

namespace objmem::storage {

// A MemoryStore in a PostgreSQL database that any number of replicas share.
// Each replica keeps its own connections: one for the writer thread, one
// for readers, one that LISTENs for other replicas' commits.
//
// The change log (table changes) never lets a reader skip a change: each
// committing transaction takes its positions by updating the one row of
// log_head as its last statement before COMMIT. That row lock is held until
// the commit is visible, so transactions take positions in commit order,
// and a snapshot that sees position p also sees every position below it.
// (Reading a plain SERIAL with WHERE seq > last would skip a row whose
// transaction drew its number early and committed late.) The cost: commits
// of all replicas are serialized over that row for the length of one
// COMMIT, which group commit amortizes.
class PostgresMemoryStore final : public MemoryStore {
 public:
  inline static constexpr int kSchemaVersion = 8;
  // The channel every commit NOTIFYs.
  inline static constexpr const char* kChannel = "objmem_changes";

  // Connects to the database, creating the schema in an empty one and
  // upgrading its schema (under an advisory lock, so replicas starting
  // together do not race). Unavailable naming the host when it does not
  // answer within `timeout`; FailedPrecondition when its schema is newer
  // than this build.
  // `replica_id`: see MemoryStore::replica_id.
  static absl::StatusOr<std::unique_ptr<PostgresMemoryStore>> Open(
      const PostgresAddress& address, std::chrono::milliseconds timeout,
      std::string replica_id = "");

  // A connection of its own to the database for a store of one of the
  // memory's tables (TokenStore's `tokens`, SightingStore's `sightings`):
  // FailedPrecondition saying so when Open has not created the table yet;
  // Unavailable as Open's.
  static absl::StatusOr<std::unique_ptr<PostgresConnection>> ConnectTable(
      const PostgresAddress& address, std::chrono::milliseconds timeout,
      std::string_view table);

  const std::string& location() const override { return address_.display; }
  // Unimplemented: back up PostgreSQL with pg_dump or its own replication.
  absl::StatusOr<BackupSummary> Backup(
      const std::string& destination) const override;
  absl::StatusOr<std::optional<std::string>> Configuration() override;
  absl::Status SetConfiguration(const std::string& configuration) override;
  absl::StatusOr<Inserted> CommitInserts(
      std::span<const Insertion> insertions,
      std::optional<LogRead> then_read = std::nullopt) override;
  absl::StatusOr<Removal> CommitDelete(InstanceId id,
                                       const Requester& requester) override;
  absl::StatusOr<Removal> CommitForget(const std::string& label,
                                       const Requester& requester) override;
  // With binary COPY in one REPEATABLE READ snapshot.
  absl::StatusOr<MemoryVersion> LoadInstances(
      const std::function<absl::Status(Instance)>& visit) override;
  absl::Status LoadClouds(
      const std::function<absl::Status(InstanceId, PointCloud)>& visit)
      override;
  absl::Status UpdateViews(
      std::span<const std::pair<InstanceId, ObjectView>> views,
      const std::string& configuration, const Requester& requester) override;
  absl::StatusOr<std::vector<LoggedChange>> ReadLog(
      const LogRead& read) override;
  // LISTEN/NOTIFY (a commit's notification names the replica that made it,
  // so a replica is not woken by its own commits); after a lost connection it
  // reconnects and LISTENs again (and reports true, since changes may have been
  // missed meanwhile). A channel quiet for the connect timeout is asked
  // whether it is still there, so a half-open connection is noticed.
  absl::StatusOr<bool> WaitForChange(
      std::chrono::milliseconds timeout) override;
  // Table replicas; a restarted replica registers under its new id.
  const std::string& replica_id() const override { return replica_id_; }
  absl::Status RegisterReplica(const std::string& address) override;
  absl::StatusOr<std::string> ReplicaAddress(
      const std::string& replica_id) override;
  absl::StatusOr<std::vector<InstanceRecord>> List(const InstanceFilter& filter,
                                                   InstanceId after_id,
                                                   int limit) override;
  absl::StatusOr<PointCloud> Cloud(InstanceId id) override;
  absl::Status Close() override { return absl::OkStatus(); }

  // For `objmem-server migrate`: whether the database holds no instance,
  // configuration or token; instances stored under the ids they have, new
  // ids then starting at `next_id`; how many instances there are.
  absl::StatusOr<bool> IsEmpty();
  absl::Status Import(std::span<const Insertion> insertions,
                      InstanceId next_id);
  absl::StatusOr<int64_t> InstanceCount();

 private:
  PostgresMemoryStore(PostgresAddress address,
                      std::chrono::milliseconds timeout, std::string replica_id,
                      std::unique_ptr<PostgresConnection> writer,
                      std::unique_ptr<PostgresConnection> reader)
      : address_(std::move(address)),
        timeout_(timeout),
        replica_id_(std::move(replica_id)),
        writer_(std::move(writer)),
        reader_(std::move(reader)) {}
  // Stores the instances under `ids` and logs them in one transaction, with
  // `then` last, and reads `then_read` after its commit, all in one round
  // trip; sets `inserted`'s last position and log.
  absl::Status CommitWithIds(std::span<const Insertion> insertions,
                             std::span<const InstanceId> ids,
                             std::optional<PostgresStatement> then,
                             std::optional<LogRead> then_read,
                             Inserted& inserted);
  // The query of ReadLog.
  PostgresStatement LogStatement(const LogRead& read) const;
  // Runs `delete_sql` (which returns the removed rows' id and label) and
  // logs and audits what it removed.
  absl::StatusOr<Removal> CommitRemoval(LoggedChange::Kind kind,
                                        std::string_view delete_sql,
                                        PostgresParams params,
                                        std::string missing,
                                        const Requester& requester);

  const PostgresAddress address_;
  const std::chrono::milliseconds timeout_;
  const std::string replica_id_;
  std::unique_ptr<PostgresConnection> writer_;
  // Guards reader_ only: held across a query's round trip.
  std::mutex reader_mutex_;
  std::unique_ptr<PostgresConnection> reader_;
  std::vector<InstanceId> spare_ids_;  // drawn, not yet used; writer's
  std::unique_ptr<PostgresConnection> listener_;  // WaitForChange's thread
  bool listening_ = false;
  std::chrono::steady_clock::time_point last_heard_;  // on listener_
};

}  // namespace objmem::storage

#endif  // OBJMEM_STORAGE_POSTGRES_MEMORY_STORE_H_
