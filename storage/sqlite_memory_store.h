#ifndef OBJMEM_STORAGE_SQLITE_MEMORY_STORE_H_
#define OBJMEM_STORAGE_SQLITE_MEMORY_STORE_H_

#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <string>

#include "storage/memory_store.h"
#include "storage/sqlite_database.h"

namespace objmem::storage {

// A MemoryStore in two SQLite files of DIR (WAL, synchronous=FULL: a commit
// returns once the WAL is fsync'ed): objmem.db holds the descriptions, the
// change log, the configuration and the tokens; clouds.db the raw clouds.
// Apart, a memory grown by Teaches keeps its descriptors together, and a
// start reads them in large reads (together in one file, each
// descriptor's pages lay between clouds' and a start read them one by
// one). The two files belong together: `objmem backup` copies both into
// one file, which a server opened on it splits again.
//
// A write commits the clouds' file first, then objmem.db, and is
// acknowledged after both: an insert's clouds are orphans until its
// descriptors commit (given again to the next insert, or swept at the next
// open), and a removal's clouds go after its log entry, or at the next
// open, from the log. One server owns the files, so their change log only
// ever grows by that server's own commits.
class SqliteMemoryStore final : public MemoryStore {
 public:
  inline static constexpr int kSchemaVersion = 11;
  inline static constexpr const char* kFileName = "objmem.db";
  inline static constexpr const char* kCloudsFileName = "clouds.db";

  // Opens DIR's two files, creating DIR and them when absent, and upgrades
  // the schema forward (from schema 4, or a backup, by moving the clouds
  // into clouds.db: that copies them once and rewrites objmem.db).
  // FailedPrecondition when a file is not an objmem database (or is
  // corrupt, or newer than this build) or is read-only, or when clouds.db
  // is missing beside a memory that had one; Internal when a file cannot
  // be opened. With max_bytes > 0 the two files together may not grow
  // beyond it: a Commit that would is ResourceExhausted, as on a full disk,
  // and nothing of it is kept (an operator's quota, and how the disk-full
  // path is tested).
  // `replica_id`: see MemoryStore::replica_id.
  static absl::StatusOr<std::unique_ptr<SqliteMemoryStore>> Open(
      const std::string& data_dir, int64_t max_bytes = 0,
      std::string replica_id = "");

  // A connection of its own to DIR/objmem.db for a store of one of the
  // memory's tables (TokenStore's `tokens`, SightingStore's `sightings`):
  // FailedPrecondition saying so when Open has not created the table yet;
  // errors otherwise as Open's.
  static absl::StatusOr<std::unique_ptr<SqliteDatabase>> OpenTable(
      const std::string& data_dir, std::string_view table);

  const std::string& location() const override { return path_; }
  // One file with the clouds in a table of their own, copied in one read
  // transaction of both files, so writers go on meanwhile: every change
  // committed before the call is in the copy. Restored by a server opened
  // on a folder holding it as objmem.db.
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
  // Reads on kLoadReaders connections at once, each a span of the ids,
  // and visits on the calling thread, in no particular order.
  absl::StatusOr<MemoryVersion> LoadInstances(
      const std::function<absl::Status(Instance)>& visit) override;
  inline static constexpr int kLoadReaders = 8;
  absl::Status LoadClouds(
      const std::function<absl::Status(InstanceId, PointCloud)>& visit)
      override;
  absl::Status UpdateViews(
      std::span<const std::pair<InstanceId, ObjectView>> views,
      const std::string& configuration, const Requester& requester) override;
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
  // The quota's unit: SQLite's default page.
  static constexpr int64_t kPageBytes = 4096;

  SqliteMemoryStore(std::string path, std::string clouds_path,
                    std::string replica_id, int64_t max_pages,
                    std::unique_ptr<SqliteDatabase> writer,
                    std::unique_ptr<SqliteDatabase> reader)
      : path_(std::move(path)),
        clouds_path_(std::move(clouds_path)),
        replica_id_(std::move(replica_id)),
        max_pages_(max_pages),
        writer_(std::move(writer)),
        reader_(std::move(reader)) {}
  // Removes what an interrupted write left in clouds.db: the orphans of an
  // insert, and the clouds of removals logged after the last sweep.
  absl::Status SweepClouds();
  // Inside the open transaction: removes these clouds and records that the
  // log's removals are applied to clouds.db through `swept_through`.
  absl::Status DeleteClouds(std::span<const InstanceId> removed,
                            MemoryVersion swept_through);
  // Sets each file's page limit to the quota less the other's pages.
  absl::Status LimitGrowth();
  // Backup's copy into the new file `destination`.
  absl::StatusOr<BackupSummary> CopyInto(const std::string& destination) const;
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
  // Runs `delete_sql` (which returns the removed rows' id and label) and
  // logs and audits what it removed.
  absl::StatusOr<Removal> CommitRemoval(
      LoggedChange::Kind kind, std::string_view delete_sql,
      const std::function<void(SqliteStatement&)>& bind,
      std::string_view missing, const Requester& requester);

  const std::string path_;
  const std::string clouds_path_;
  const std::string replica_id_;
  const int64_t max_pages_;  // 0: no quota
  // Held across a write's two commits, and by Backup while it takes its
  // snapshots of the two files.
  mutable std::mutex commits_mutex_;
  std::unique_ptr<SqliteDatabase> writer_;
  // False once a removal's clouds could not be deleted: the next open sweeps
  // them from the log. The writer thread's.
  bool clouds_swept_ = true;
  std::mutex reader_mutex_;
  std::unique_ptr<SqliteDatabase> reader_;
  std::mutex replicas_mutex_;
  std::map<std::string, std::string> replicas_;  // id -> address
};

}  // namespace objmem::storage

#endif  // OBJMEM_STORAGE_SQLITE_MEMORY_STORE_H_
