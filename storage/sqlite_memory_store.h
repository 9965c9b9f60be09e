#ifndef OBJMEM_STORAGE_SQLITE_MEMORY_STORE_H_
#define OBJMEM_STORAGE_SQLITE_MEMORY_STORE_H_

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "storage/memory_store.h"
#include "storage/sqlite_database.h"

namespace objmem::storage {

// A MemoryStore in one SQLite file, DIR/objmem.db (WAL, synchronous=FULL:
// a commit returns once the WAL is fsync'ed). One server owns it, so its
// change log only ever grows by that server's own commits.
class SqliteMemoryStore final : public MemoryStore {
 public:
  inline static constexpr int kSchemaVersion = 4;
  inline static constexpr const char* kFileName = "objmem.db";

  // Opens DIR/objmem.db, creating DIR and the file when absent, and upgrades
  // the schema forward. FailedPrecondition when the file is not an objmem
  // database (or is corrupt, or newer than this build) or is read-only;
  // Internal when it cannot be opened. With max_bytes > 0 the file may not
  // grow beyond it: a Commit that would is ResourceExhausted, as on a full
  // disk, and nothing of it is kept (an operator's quota, and how the
  // disk-full path is tested).
  // `replica_id`: see MemoryStore::replica_id.
  static absl::StatusOr<std::unique_ptr<SqliteMemoryStore>> Open(
      const std::string& data_dir, int64_t max_bytes = 0,
      std::string replica_id = "");

  const std::string& location() const override { return path_; }
  // SQLite's online backup, in one read transaction, so writers go on
  // meanwhile: every change committed before the call is in the copy.
  absl::StatusOr<BackupSummary> Backup(
      const std::string& destination) const override;
  absl::StatusOr<std::optional<std::string>> Configuration() override;
  absl::Status SetConfiguration(const std::string& configuration) override;
  absl::StatusOr<Inserted> CommitInserts(
      std::span<const Insertion> insertions,
      std::optional<LogRead> then_read = std::nullopt) override;
  absl::StatusOr<Removal> CommitDelete(InstanceId id) override;
  absl::StatusOr<Removal> CommitForget(const std::string& label) override;
  // Reads on kLoadReaders connections at once, each a span of the ids (in
  // a file grown by Teaches the descriptors' pages lie between the
  // clouds', and one reader waits for each page in turn), and visits on
  // the calling thread, in no particular order.
  absl::StatusOr<MemoryVersion> LoadInstances(
      const std::function<absl::Status(Instance)>& visit) override;
  inline static constexpr int kLoadReaders = 8;
  absl::Status LoadClouds(
      const std::function<absl::Status(InstanceId, PointCloud)>& visit)
      override;
  absl::Status UpdateViews(
      std::span<const std::pair<InstanceId, ObjectView>> views,
      const std::string& configuration) override;
  absl::StatusOr<std::vector<LoggedChange>> ReadLog(
      const LogRead& read) override;
  // Nobody else writes the file: sleeps `timeout` and returns false.
  absl::StatusOr<bool> WaitForChange(
      std::chrono::milliseconds timeout) override;
  // One server owns the file: the registry is its own, in RAM.
  const std::string& replica_id() const override { return replica_id_; }
  absl::Status RegisterReplica(const std::string& address) override;
  absl::StatusOr<std::string> ReplicaAddress(
      const std::string& replica_id) override;
  absl::StatusOr<std::vector<InstanceRecord>> List(const InstanceFilter& filter,
                                                   InstanceId after_id,
                                                   int limit) override;
  absl::StatusOr<PointCloud> Cloud(InstanceId id) override;
  // Moves the WAL's content into the database file.
  absl::Status Close() override;

  // For `objmem-server migrate`: every instance with its raw cloud, in id
  // order; returns the id a new instance would get.
  absl::StatusOr<InstanceId> Export(
      const std::function<absl::Status(Instance, PointCloud)>& visit);

 private:
  SqliteMemoryStore(std::string path, std::string replica_id,
                    std::unique_ptr<SqliteDatabase> writer,
                    std::unique_ptr<SqliteDatabase> reader)
      : path_(std::move(path)),
        replica_id_(std::move(replica_id)),
        writer_(std::move(writer)),
        reader_(std::move(reader)) {}
  // Instances on their way from LoadInstances' readers to its caller.
  class LoadQueue;
  // Reads the instances with ids in [from, to] on a connection of its own,
  // into `queue`, until they are read or the queue is stopped.
  absl::Status ReadInstances(InstanceId from, InstanceId to,
                             LoadQueue& queue) const;
  absl::StatusOr<MemoryVersion> LogHead();
  absl::StatusOr<InstanceId> NextInstanceId();
  // Appends one change to the log inside the open transaction.
  absl::StatusOr<MemoryVersion> AppendToLog(
      LoggedChange::Kind kind, InstanceId id,
      std::span<const InstanceId> removed);
  absl::StatusOr<Removal> CommitRemoval(
      LoggedChange::Kind kind, std::string_view select_ids,
      const std::function<void(SqliteStatement&)>& bind,
      std::string_view missing);

  const std::string path_;
  const std::string replica_id_;
  std::unique_ptr<SqliteDatabase> writer_;
  std::mutex reader_mutex_;
  std::unique_ptr<SqliteDatabase> reader_;
  std::mutex replicas_mutex_;
  std::map<std::string, std::string> replicas_;  // id -> address
};

}  // namespace objmem::storage

#endif  // OBJMEM_STORAGE_SQLITE_MEMORY_STORE_H_
