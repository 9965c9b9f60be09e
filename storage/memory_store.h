#ifndef OBJMEM_STORAGE_MEMORY_STORE_H_
#define OBJMEM_STORAGE_MEMORY_STORE_H_

// The storage room: a perceptual memory and its tokens, durable in SQLite
// (sqlite3.h stays in .cc files). It may use the memory room's types only.

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "cloud/point_cloud.h"
#include "memory/instance.h"
#include "storage/sqlite_database.h"

namespace objmem::storage {

// One change to the memory, applied with others in one transaction.
struct MemoryChange {
  enum class Kind { kInsert, kDelete, kForget };
  Kind kind = Kind::kInsert;
  const Instance* instance = nullptr;  // kInsert
  const PointCloud* cloud = nullptr;   // kInsert: the view as received
  InstanceId id = 0;                   // kDelete
  std::string label;                   // kForget
};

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
};

// The durable home of one perceptual memory: an SQLite file (WAL,
// synchronous=FULL) holding every instance with its description,
// provenance and raw cloud, and the memory's configuration.
//
// Durability: Commit() returns only after SQLite has fsync'ed the WAL, so an
// acknowledged change survives a process kill or power loss. Concurrent
// changes are meant to be batched by the caller into one Commit (group
// commit): the fsync is the cost, not the rows.
//
// Thread-safety: Commit, Load*, SetConfiguration and UpdateViews must come
// from one writer thread at a time; List and PointCount may be called from
// any thread concurrently with it (a separate read connection).
class MemoryStore {
 public:
  inline static constexpr int kSchemaVersion = 2;
  inline static constexpr const char* kFileName = "objmem.db";

  // Opens DIR/objmem.db, creating DIR and the file when absent, and migrates
  // the schema forward. FailedPrecondition when the file is not an objmem
  // database (or is corrupt, or newer than this build) or is read-only;
  // Internal when it cannot be opened. With max_bytes > 0 the file may not
  // grow beyond it: a Commit that would is ResourceExhausted, as on a full
  // disk, and nothing of it is kept (an operator's quota, and how the
  // disk-full path is tested).
  static absl::StatusOr<std::unique_ptr<MemoryStore>> Open(
      const std::string& data_dir, int64_t max_bytes = 0);

  MemoryStore(const MemoryStore&) = delete;
  MemoryStore& operator=(const MemoryStore&) = delete;

  const std::string& path() const { return path_; }

  struct BackupSummary {
    int64_t instance_count = 0;
    int64_t bytes = 0;
  };
  // Writes a consistent copy of the database to `destination` (SQLite's
  // online backup, in one read transaction, so writers go on meanwhile):
  // every change committed before the call is in it. InvalidArgument for a
  // relative path or the database itself, NotFound when the folder is
  // missing, AlreadyExists when the file exists. Thread-safe: it uses
  // connections of its own.
  absl::StatusOr<BackupSummary> Backup(const std::string& destination) const;

  // The configuration the memory was built with, or nullopt for a new one.
  absl::StatusOr<std::optional<std::string>> Configuration();
  absl::Status SetConfiguration(const std::string& configuration);

  // One more than the largest instance id ever committed (ids are never
  // reused, even after deletion); 1 for a new memory.
  absl::StatusOr<InstanceId> NextInstanceId();

  // Applies the changes in one durable transaction; all or none. Inserts
  // must carry ids >= NextInstanceId(), which then moves past them.
  // ResourceExhausted when the disk is full.
  absl::Status Commit(std::span<const MemoryChange> changes);

  // Visits every instance (description and provenance, no cloud) in id
  // order; stops at the first error `visit` returns.
  absl::Status LoadInstances(
      const std::function<absl::Status(Instance)>& visit);

  // Visits every instance's raw cloud, for re-description.
  absl::Status LoadClouds(
      const std::function<absl::Status(InstanceId, PointCloud)>& visit);

  // Replaces descriptions and the configuration in one transaction.
  absl::Status UpdateViews(
      std::span<const std::pair<InstanceId, ObjectView>> views,
      const std::string& configuration);

  // Instances with id > after_id matching the filter, at most `limit`, in id
  // order.
  absl::StatusOr<std::vector<InstanceRecord>> List(const InstanceFilter& filter,
                                                   InstanceId after_id,
                                                   int limit);

  // NotFound when there is no such instance.
  absl::StatusOr<int64_t> PointCount(InstanceId id);

  // Moves the WAL's content into the database file (used at shutdown).
  absl::Status Checkpoint();

 private:
  MemoryStore(std::string path, std::unique_ptr<SqliteDatabase> writer,
              std::unique_ptr<SqliteDatabase> reader)
      : path_(std::move(path)),
        writer_(std::move(writer)),
        reader_(std::move(reader)) {}

  const std::string path_;
  std::unique_ptr<SqliteDatabase> writer_;
  std::mutex reader_mutex_;
  std::unique_ptr<SqliteDatabase> reader_;
};

}  // namespace objmem::storage

#endif  // OBJMEM_STORAGE_MEMORY_STORE_H_
