#include "storage/sqlite_memory_store.h"

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <numeric>
#include <optional>
#include <thread>
#include <vector>

#include "absl/cleanup/cleanup.h"
#include "absl/strings/str_cat.h"
#include "storage/instance_codec.h"
#include "storage/sqlite_audit_trail.h"
#include "storage/sqlite_review_queue.h"

namespace objmem::storage {
namespace {

// Schema upgrades: kSchemaUpgrades[v] takes a database from user_version v to
// v + 1.
constexpr const char* kSchemaUpgrades[] = {
    // 0 -> 1
    "CREATE TABLE meta ("
    "  key TEXT PRIMARY KEY,"
    "  value TEXT NOT NULL);"
    "CREATE TABLE instances ("
    "  id INTEGER PRIMARY KEY,"
    "  label TEXT NOT NULL,"
    "  robot_id TEXT NOT NULL,"
    "  created_unix_micros INTEGER NOT NULL,"
    "  event INTEGER NOT NULL,"  // 0 teach, 1 correct
    "  shape BLOB NOT NULL,"     // float32[], host (little-endian) order
    "  color BLOB NOT NULL,"     // float32[ColorDescriptorSize]
    "  point_count INTEGER NOT NULL,"
    "  cloud_xyz BLOB NOT NULL,"   // float32[3 * point_count]
    "  cloud_rgb BLOB NOT NULL);"  // uint8[3 * point_count] or empty
    "CREATE INDEX instances_by_label ON instances(label, id);"
    "CREATE INDEX instances_by_robot ON instances(robot_id, id);",
    // 1 -> 2: per-robot bearer tokens (TokenStore), kept as SHA-256 only.
    "CREATE TABLE tokens ("
    "  sha256 TEXT PRIMARY KEY,"
    "  robot_id TEXT NOT NULL,"
    "  role TEXT NOT NULL,"
    "  created_unix_micros INTEGER NOT NULL);"
    "CREATE INDEX tokens_by_robot ON tokens(robot_id);",
    // 2 -> 3: the change log (see MemoryStore::ReadLog). Instances stored
    // before it are at version 0.
    "CREATE TABLE changes ("
    "  position INTEGER PRIMARY KEY,"
    "  kind INTEGER NOT NULL,"         // LoggedChange::Kind
    "  instance_id INTEGER NOT NULL,"  // kInsert: the new instance
    "  origin TEXT NOT NULL,"          // the replica that committed it
    "  removed BLOB NOT NULL);",  // int64[]: what a delete or forget removed
    // 3 -> 4: the raw clouds in a table of their own. In one row, a 24 KB
    // cloud came after the 4.7 KB of descriptors, so the descriptors' pages
    // lay between the clouds' and a start-up read the whole file to load
    // a sixth of it. The tables are copied, descriptors first, so that an
    // upgraded file has them together too (the old table's pages are left
    // free inside the file, for later writes).
    "CREATE TABLE descriptors ("
    "  id INTEGER PRIMARY KEY,"
    "  label TEXT NOT NULL,"
    "  robot_id TEXT NOT NULL,"
    "  created_unix_micros INTEGER NOT NULL,"
    "  event INTEGER NOT NULL,"
    "  shape BLOB NOT NULL,"
    "  color BLOB NOT NULL,"
    "  point_count INTEGER NOT NULL);"
    "INSERT INTO descriptors SELECT id, label, robot_id, "
    "  created_unix_micros, event, shape, color, point_count "
    "  FROM instances ORDER BY id;"
    "CREATE TABLE clouds ("
    "  id INTEGER PRIMARY KEY REFERENCES descriptors(id) ON DELETE CASCADE,"
    "  cloud_xyz BLOB NOT NULL,"   // float32[3 * point_count]
    "  cloud_rgb BLOB NOT NULL);"  // uint8[3 * point_count] or empty
    "INSERT INTO clouds SELECT id, cloud_xyz, cloud_rgb FROM instances "
    "  ORDER BY id;"
    "DROP TABLE instances;"
    "ALTER TABLE descriptors RENAME TO instances;"
    "CREATE INDEX instances_by_label ON instances(label, id);"
    "CREATE INDEX instances_by_robot ON instances(robot_id, id);",
    // 4 -> 5: the raw clouds leave for a file of their own, DIR/clouds.db
    // (MoveCloudsOut, which runs whenever this file holds a clouds table).
    // In one file, a memory grown by Teaches lays each descriptor's pages
    // between clouds', and a start reads them in a million small reads.
    "",
    // 5 -> 6: where tracked objects were last seen (SightingStore).
    "CREATE TABLE sightings ("
    "  robot_id TEXT NOT NULL,"
    "  session TEXT NOT NULL,"
    "  session_opened_unix_micros INTEGER NOT NULL,"
    "  track_id INTEGER NOT NULL,"
    "  label TEXT NOT NULL,"
    "  frame TEXT NOT NULL,"
    "  first_seen_unix_micros INTEGER NOT NULL,"
    "  last_seen_unix_micros INTEGER NOT NULL,"
    "  state BLOB NOT NULL,"  // float64[SightingStore::kStateValues]
    "  PRIMARY KEY (robot_id, session, session_opened_unix_micros,"
    "    track_id));"
    "CREATE INDEX sightings_by_label ON sightings(label,"
    "  last_seen_unix_micros);"
    "CREATE INDEX sightings_by_time ON sightings(last_seen_unix_micros);",
    // 6 -> 7: when each token was last used (TokenStore), to the minute,
    // and when it expires (0: never).
    "ALTER TABLE tokens ADD COLUMN last_used_unix_micros INTEGER NOT NULL "
    "  DEFAULT 0;"
    "ALTER TABLE tokens ADD COLUMN expires_unix_micros INTEGER NOT NULL "
    "  DEFAULT 0;",
    // 7 -> 8: who asked for each change (AuditTrail). Written with every
    // change, so kept to one index beside the table: the rowid follows
    // time, which serves the retention's removals and the time filter.
    "CREATE TABLE audit ("
    "  id INTEGER PRIMARY KEY,"
    "  unix_micros INTEGER NOT NULL,"
    "  robot_id TEXT NOT NULL,"
    "  token_id TEXT NOT NULL,"
    "  replica_id TEXT NOT NULL,"
    "  action INTEGER NOT NULL,"  // AuditAction
    "  target TEXT NOT NULL,"
    "  role TEXT NOT NULL,"
    "  instance_id INTEGER NOT NULL,"
    "  count INTEGER NOT NULL,"
    "  memory_version INTEGER NOT NULL);"
    "CREATE INDEX audit_by_robot ON audit(robot_id, id);",
    // 8 -> 9: the answers to review (ReviewQueue), each with its view.
    kSqliteReviewTable,
    // 9 -> 10: a token's own limits (CallLimits, TokenStore::LimitColumns).
    "ALTER TABLE tokens ADD COLUMN max_calls_in_flight INTEGER NOT NULL "
    "  DEFAULT -1;"
    "ALTER TABLE tokens ADD COLUMN max_millicalls_per_second INTEGER NOT NULL "
    "  DEFAULT -1;",
    // 10 -> 11: where a view stored by a Correct of a track was seen
    // (Provenance::track); NULL for every other instance.
    "ALTER TABLE instances ADD COLUMN track_robot_id TEXT;"
    "ALTER TABLE instances ADD COLUMN track_session TEXT;"
    "ALTER TABLE instances ADD COLUMN track_id INTEGER;"
    "ALTER TABLE instances ADD COLUMN track_stamp REAL;",
};
static_assert(std::size(kSchemaUpgrades) == SqliteMemoryStore::kSchemaVersion);

// The clouds file: each instance's raw cloud by id, and how far the log's
// removals have been applied to it (see SqliteMemoryStore's header).
constexpr int64_t kCloudsSchemaVersion = 1;
// The main file's schema from which the clouds live in the clouds file.
constexpr int64_t kCloudsApartSince = 5;
constexpr const char* kCloudsSchema =
    "CREATE TABLE IF NOT EXISTS clouds.clouds ("
    "  id INTEGER PRIMARY KEY,"
    "  cloud_xyz BLOB NOT NULL,"   // float32[3 * point_count]
    "  cloud_rgb BLOB NOT NULL);"  // uint8[3 * point_count] or empty
    "CREATE TABLE IF NOT EXISTS clouds.meta ("
    "  key TEXT PRIMARY KEY,"
    "  value INTEGER NOT NULL);";

// Whether schema `schema` of the connection holds table `table`.
absl::StatusOr<bool> HasTable(SqliteDatabase& db, std::string_view schema,
                              std::string_view table) {
  absl::StatusOr<SqliteStatement> query = SqliteStatement::Prepare(
      db, absl::StrCat("SELECT COUNT(*) FROM ", std::string(schema),
                       ".sqlite_master WHERE type = 'table' AND name = ?1"));
  if (!query.ok()) return query.status();
  query->BindText(1, table);
  absl::StatusOr<bool> row = query->Step();
  if (!row.ok()) return row.status();
  return query->ColumnInt(0) > 0;
}

// The first column of a query's first row, or `otherwise` without a row.
absl::StatusOr<int64_t> Value(SqliteDatabase& db, std::string_view sql,
                              int64_t otherwise = 0) {
  absl::StatusOr<SqliteStatement> query = SqliteStatement::Prepare(db, sql);
  if (!query.ok()) return query.status();
  absl::StatusOr<bool> row = query->Step();
  if (!row.ok()) return row.status();
  return *row ? query->ColumnInt(0) : otherwise;
}

// Runs `sql` in one transaction of its own, committed.
absl::Status ExecuteInTransaction(SqliteDatabase& db, std::string_view sql) {
  absl::StatusOr<SqliteTransaction> transaction = SqliteTransaction::Begin(db);
  if (!transaction.ok()) return transaction.status();
  if (absl::Status done = db.Execute(sql); !done.ok()) return done;
  return transaction->Commit();
}

// Runs `work` under a rollback journal, with freed pages left as they are.
// `work` may copy whole tables (the memory's size): WAL would write their
// pages twice, and hold a WAL as large as the memory meanwhile. Only this
// connection is open, so the mode can change (Open sets WAL again). A
// dropped table's pages are freed without being zeroed (Debian's SQLite
// zeroes freed pages by default, which would journal each): they hold
// copies of what the new tables hold.
absl::Status InRollbackJournal(SqliteDatabase& db,
                               const std::function<absl::Status()>& work) {
  absl::StatusOr<int64_t> zeroes = Value(db, "PRAGMA secure_delete");
  if (!zeroes.ok()) return zeroes.status();
  if (absl::Status journal = db.Execute(
          "PRAGMA journal_mode = DELETE; PRAGMA secure_delete = OFF");
      !journal.ok()) {
    return journal;
  }
  if (absl::Status done = work(); !done.ok()) return done;
  // Deletions zero their pages again where SQLite was built to.
  return db.Execute(absl::StrCat("PRAGMA secure_delete = ", *zeroes));
}

// Takes the main file's schema to kSchemaVersion.
absl::Status UpgradeSchema(SqliteDatabase& db) {
  absl::StatusOr<int64_t> version = Value(db, "PRAGMA main.user_version");
  if (!version.ok()) return version.status();
  if (*version > SqliteMemoryStore::kSchemaVersion) {
    return absl::FailedPreconditionError(absl::StrCat(
        "database schema version ", *version, " is newer than this server's ",
        SqliteMemoryStore::kSchemaVersion, "; upgrade objmem-server"));
  }
  if (*version == SqliteMemoryStore::kSchemaVersion) return absl::OkStatus();
  return InRollbackJournal(db, [&]() -> absl::Status {
    for (int64_t v = *version; v < SqliteMemoryStore::kSchemaVersion; ++v) {
      if (absl::Status applied = ExecuteInTransaction(
              db, absl::StrCat(kSchemaUpgrades[v],
                               "PRAGMA main.user_version = ", v + 1));
          !applied.ok()) {
        return applied;
      }
    }
    return absl::OkStatus();
  });
}

// Where the main file holds a clouds table (one upgraded from schema 4, or
// a backup), its clouds replace the clouds file's, then the table is
// dropped and the main file rewritten, so that its descriptors lie
// together and the space the clouds took goes back to the disk. Each step
// commits before the next and repeats harmlessly, so a kill in between
// only leaves it for the next open. Needs the clouds file attached.
absl::Status MoveCloudsOut(SqliteDatabase& db) {
  absl::StatusOr<bool> held = HasTable(db, "main", "clouds");
  if (!held.ok()) return held.status();
  if (!*held) return absl::OkStatus();
  return InRollbackJournal(db, [&]() -> absl::Status {
    if (absl::Status moved = ExecuteInTransaction(
            db,
            "DELETE FROM clouds.clouds;"
            "INSERT INTO clouds.clouds SELECT id, cloud_xyz, cloud_rgb "
            "  FROM main.clouds ORDER BY id;"
            "INSERT INTO clouds.meta(key, value) "
            "  SELECT 'swept_through', COALESCE(MAX(position), 0) "
            "  FROM main.changes WHERE true "
            "  ON CONFLICT(key) DO UPDATE SET value = excluded.value");
        !moved.ok()) {
      return moved;
    }
    if (absl::Status dropped =
            ExecuteInTransaction(db, "DROP TABLE main.clouds");
        !dropped.ok()) {
      return dropped;
    }
    return db.Execute("VACUUM main");
  });
}

// The instance in columns id, label, robot_id, created_unix_micros, event,
// shape, color from `first` on.
absl::StatusOr<Instance> InstanceFromRow(const SqliteStatement& row,
                                         int first) {
  return DecodeInstance({row.ColumnInt(first), row.ColumnText(first + 1),
                         row.ColumnText(first + 2), row.ColumnInt(first + 3),
                         row.ColumnInt(first + 4), row.ColumnBlob(first + 5),
                         row.ColumnBlob(first + 6)});
}

// Columns robot_id, created_unix_micros, event from `first_column` on.
absl::StatusOr<Provenance> ReadProvenance(const SqliteStatement& row,
                                          int first_column) {
  absl::StatusOr<LearningEvent> event =
      EventFromCode(row.ColumnInt(first_column + 2));
  if (!event.ok()) return event.status();
  return Provenance{row.ColumnText(first_column),
                    row.ColumnInt(first_column + 1), *event};
}

// Columns track_robot_id, track_session, track_id, track_stamp from
// `first_column` on: NULL for an instance not stored from a track.
std::optional<TrackOrigin> ReadTrack(const SqliteStatement& row,
                                     int first_column) {
  if (row.ColumnIsNull(first_column)) return std::nullopt;
  return TrackOrigin{
      row.ColumnText(first_column), row.ColumnText(first_column + 1),
      row.ColumnInt(first_column + 2), row.ColumnDouble(first_column + 3)};
}

// Binds `track`'s columns at parameters `first`.. (left NULL without one).
void BindTrack(SqliteStatement& statement, int first,
               const std::optional<TrackOrigin>& track) {
  if (!track) return;
  statement.BindText(first, track->robot_id);
  statement.BindText(first + 1, track->session);
  statement.BindInt(first + 2, track->track_id);
  statement.BindDouble(first + 3, track->stamp);
}

}  // namespace

// Chunks of instances from the readers, at most kMaxChunks waiting: a
// reader waits for the caller once that many are read ahead, so RAM stays
// bounded. Thread-safe.
class SqliteMemoryStore::LoadQueue {
 public:
  static constexpr size_t kChunk = 128;
  static constexpr size_t kMaxChunks = 16;

  explicit LoadQueue(int readers) : readers_(readers) {}

  // Waits for room; false once the queue is stopped (the reader should
  // end).
  bool Push(std::vector<Instance> chunk) {
    std::unique_lock lock(mutex_);
    changed_.wait(lock,
                  [&] { return stopped_ || chunks_.size() < kMaxChunks; });
    if (stopped_) return false;
    chunks_.push_back(std::move(chunk));
    changed_.notify_all();
    return true;
  }
  // A reader is done, with its error if it failed: that stops the queue.
  void Finish(absl::Status status) {
    std::lock_guard lock(mutex_);
    --readers_;
    if (!status.ok()) {
      if (error_.ok()) error_ = std::move(status);
      stopped_ = true;
    }
    changed_.notify_all();
  }
  // The next chunk; nullopt once every reader is done and every chunk
  // taken, or the queue stopped.
  std::optional<std::vector<Instance>> Pop() {
    std::unique_lock lock(mutex_);
    changed_.wait(
        lock, [&] { return stopped_ || !chunks_.empty() || readers_ == 0; });
    if (stopped_ || chunks_.empty()) return std::nullopt;
    std::vector<Instance> chunk = std::move(chunks_.front());
    chunks_.pop_front();
    changed_.notify_all();
    return chunk;
  }
  void Stop() {
    std::lock_guard lock(mutex_);
    stopped_ = true;
    changed_.notify_all();
  }
  // The first reader's error.
  absl::Status error() {
    std::lock_guard lock(mutex_);
    return error_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::vector<Instance>> chunks_;
  int readers_;
  bool stopped_ = false;
  absl::Status error_;
};

namespace {

// FailedPrecondition when the main file already gave its clouds to a clouds
// file (schema 5, no clouds table of its own) and holds instances, but the
// clouds file is gone: opening would make an empty one, and the memory
// could never be described again.
absl::Status CheckCloudsFileKept(SqliteDatabase& db,
                                 const std::string& clouds_path) {
  std::error_code error;
  if (std::filesystem::exists(clouds_path, error)) return absl::OkStatus();
  absl::StatusOr<int64_t> version = Value(db, "PRAGMA main.user_version");
  if (!version.ok()) return version.status();
  if (*version < kCloudsApartSince) return absl::OkStatus();
  absl::StatusOr<bool> held = HasTable(db, "main", "clouds");
  if (!held.ok()) return held.status();
  if (*held) return absl::OkStatus();
  absl::StatusOr<int64_t> instances =
      Value(db, "SELECT COUNT(*) FROM main.instances");
  if (!instances.ok()) return instances.status();
  if (*instances == 0) return absl::OkStatus();
  return absl::FailedPreconditionError(absl::StrCat(
      "database ", clouds_path, " is missing, and the memory beside it holds ",
      *instances,
      " instances whose raw clouds it kept; restore the folder from a "
      "backup (objmem.db and clouds.db belong together)"));
}

}  // namespace

absl::StatusOr<std::unique_ptr<SqliteDatabase>> SqliteMemoryStore::OpenTable(
    const std::string& data_dir, std::string_view table) {
  absl::StatusOr<std::unique_ptr<SqliteDatabase>> db = SqliteDatabase::Open(
      (std::filesystem::path(data_dir) / kFileName).string(),
      /*create=*/false);
  if (!db.ok()) return db.status();
  absl::StatusOr<bool> present = HasTable(**db, "main", table);
  if (!present.ok()) return present.status();
  if (!*present) {
    return absl::FailedPreconditionError(
        absl::StrCat(data_dir, " has no ", std::string(table),
                     " table yet: open its memory store first"));
  }
  return db;
}

absl::StatusOr<std::unique_ptr<SqliteMemoryStore>> SqliteMemoryStore::Open(
    const std::string& data_dir, int64_t max_bytes, std::string replica_id) {
  std::error_code error;
  std::filesystem::create_directories(data_dir, error);
  if (error) {
    return absl::InternalError(absl::StrCat("cannot create data directory ",
                                            data_dir, ": ", error.message()));
  }
  const std::filesystem::path dir(data_dir);
  const std::string path = (dir / kFileName).string();
  const std::string clouds_path = (dir / kCloudsFileName).string();
  absl::StatusOr<std::unique_ptr<SqliteDatabase>> writer =
      SqliteDatabase::Open(path, /*create=*/true);
  if (!writer.ok()) return writer.status();
  SqliteDatabase& db = **writer;
  if (absl::Status kept = CheckCloudsFileKept(db, clouds_path); !kept.ok()) {
    return kept;
  }
  if (absl::Status attached = db.Attach(clouds_path, "clouds");
      !attached.ok()) {
    return attached;
  }
  absl::StatusOr<int64_t> clouds_version =
      Value(db, "PRAGMA clouds.user_version");
  if (!clouds_version.ok()) return clouds_version.status();
  if (*clouds_version > kCloudsSchemaVersion) {
    return absl::FailedPreconditionError(
        absl::StrCat("database ", clouds_path, " has schema version ",
                     *clouds_version, ", newer than this server's ",
                     kCloudsSchemaVersion, "; upgrade objmem-server"));
  }
  // synchronous=FULL fsyncs the WAL at every commit, so an acknowledged
  // write survives power loss (NORMAL would only survive a process crash).
  if (absl::Status pragmas = db.Execute(absl::StrCat(
          "PRAGMA main.synchronous = FULL; PRAGMA clouds.synchronous = FULL;"
          "PRAGMA foreign_keys = ON;",
          kCloudsSchema,
          "PRAGMA clouds.user_version = ", kCloudsSchemaVersion));
      !pragmas.ok()) {
    return pragmas;
  }
  if (absl::Status upgraded = UpgradeSchema(db); !upgraded.ok()) {
    return upgraded;
  }
  if (absl::Status moved = MoveCloudsOut(db); !moved.ok()) return moved;
  // journal_mode=WAL, on both files, lets readers run beside the writer (set
  // after the upgrade, which runs under a rollback journal).
  if (absl::Status wal = db.Execute("PRAGMA journal_mode = WAL"); !wal.ok()) {
    return wal;
  }
  absl::StatusOr<std::unique_ptr<SqliteDatabase>> reader =
      SqliteDatabase::Open(path, /*create=*/false);
  if (!reader.ok()) return reader.status();
  if (absl::Status attached = (*reader)->Attach(clouds_path, "clouds");
      !attached.ok()) {
    return attached;
  }
  std::unique_ptr<SqliteMemoryStore> store(new SqliteMemoryStore(
      path, clouds_path, std::move(replica_id), max_bytes / kPageBytes,
      *std::move(writer), *std::move(reader)));
  if (absl::Status swept = store->SweepClouds(); !swept.ok()) return swept;
  return store;
}

absl::Status SqliteMemoryStore::SweepClouds() {
  absl::StatusOr<InstanceId> next = NextInstanceId();
  if (!next.ok()) return next.status();
  absl::StatusOr<SqliteTransaction> transaction =
      SqliteTransaction::Begin(*writer_);
  if (!transaction.ok()) return transaction.status();
  absl::StatusOr<SqliteStatement> orphans = SqliteStatement::Prepare(
      *writer_, "DELETE FROM clouds.clouds WHERE id >= ?1");
  if (!orphans.ok()) return orphans.status();
  orphans->BindInt(1, *next);
  if (absl::Status done = orphans->Run(); !done.ok()) return done;
  absl::StatusOr<MemoryVersion> swept = Value(
      *writer_, "SELECT value FROM clouds.meta WHERE key = 'swept_through'");
  if (!swept.ok()) return swept.status();
  absl::StatusOr<SqliteStatement> removals = SqliteStatement::Prepare(
      *writer_,
      "SELECT removed FROM main.changes WHERE position > ?1 AND kind <> 0");
  if (!removals.ok()) return removals.status();
  removals->BindInt(1, *swept);
  std::vector<InstanceId> removed;
  while (true) {
    absl::StatusOr<bool> row = removals->Step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    absl::StatusOr<std::vector<InstanceId>> ids =
        FromBytes<InstanceId>(removals->ColumnBlob(0), "removed");
    if (!ids.ok()) return ids.status();
    removed.insert(removed.end(), ids->begin(), ids->end());
  }
  absl::StatusOr<MemoryVersion> head = LogHead();
  if (!head.ok()) return head.status();
  if (absl::Status done = DeleteClouds(removed, *head); !done.ok()) {
    return done;
  }
  return transaction->Commit();
}

absl::Status SqliteMemoryStore::DeleteClouds(
    std::span<const InstanceId> removed, MemoryVersion swept_through) {
  absl::StatusOr<SqliteStatement> remove = SqliteStatement::Prepare(
      *writer_, "DELETE FROM clouds.clouds WHERE id = ?1");
  if (!remove.ok()) return remove.status();
  for (InstanceId id : removed) {
    remove->BindInt(1, id);
    if (absl::Status done = remove->Run(); !done.ok()) return done;
  }
  absl::StatusOr<SqliteStatement> mark = SqliteStatement::Prepare(
      *writer_,
      "INSERT INTO clouds.meta(key, value) VALUES('swept_through', ?1) "
      "ON CONFLICT(key) DO UPDATE SET value = excluded.value");
  if (!mark.ok()) return mark.status();
  mark->BindInt(1, swept_through);
  return mark->Run();
}

absl::Status SqliteMemoryStore::LimitGrowth() {
  if (max_pages_ <= 0) return absl::OkStatus();
  absl::StatusOr<int64_t> main_pages =
      Value(*writer_, "PRAGMA main.page_count");
  if (!main_pages.ok()) return main_pages.status();
  absl::StatusOr<int64_t> cloud_pages =
      Value(*writer_, "PRAGMA clouds.page_count");
  if (!cloud_pages.ok()) return cloud_pages.status();
  // SQLite never sets a limit below what a file already holds.
  return writer_->Execute(
      absl::StrCat("PRAGMA main.max_page_count = ",
                   std::max<int64_t>(2, max_pages_ - *cloud_pages),
                   "; PRAGMA clouds.max_page_count = ",
                   std::max<int64_t>(2, max_pages_ - *main_pages)));
}

absl::StatusOr<MemoryStore::BackupSummary> SqliteMemoryStore::Backup(
    const std::string& destination) const {
  namespace fs = std::filesystem;
  const fs::path target(destination);
  if (destination.empty() || !target.is_absolute()) {
    return absl::InvalidArgumentError(
        absl::StrCat("backup destination '", destination,
                     "' must be an absolute path on the server's machine"));
  }
  std::error_code error;
  if (!fs::is_directory(target.parent_path(), error)) {
    return absl::NotFoundError(absl::StrCat("backup destination folder ",
                                            target.parent_path().string(),
                                            " does not exist"));
  }
  if (fs::exists(target, error)) {
    if (fs::equivalent(target, fs::path(path_), error) ||
        fs::equivalent(target, fs::path(clouds_path_), error)) {
      return absl::InvalidArgumentError(absl::StrCat(
          "backup destination ", destination, " is the live database itself"));
    }
    return absl::AlreadyExistsError(absl::StrCat(
        "backup destination ", destination, " exists; choose a new file"));
  }
  absl::StatusOr<BackupSummary> summary = CopyInto(destination);
  if (!summary.ok()) fs::remove(target, error);
  return summary;
}

absl::StatusOr<MemoryStore::BackupSummary> SqliteMemoryStore::CopyInto(
    const std::string& destination) const {
  {
    // The copy's schema: this file's, with the clouds table of schema 4,
    // which the server that opens the copy moves into a clouds file.
    absl::StatusOr<std::unique_ptr<SqliteDatabase>> copy =
        SqliteDatabase::Open(destination, /*create=*/true);
    if (!copy.ok()) return copy.status();
    if (absl::Status made = UpgradeSchema(**copy); !made.ok()) return made;
  }
  absl::StatusOr<std::unique_ptr<SqliteDatabase>> source =
      SqliteDatabase::Open(path_, /*create=*/false);
  if (!source.ok()) return source.status();
  SqliteDatabase& db = **source;
  if (absl::Status attached = db.Attach(clouds_path_, "clouds");
      !attached.ok()) {
    return attached;
  }
  if (absl::Status attached = db.Attach(destination, "copy"); !attached.ok()) {
    return attached;
  }
  absl::StatusOr<std::vector<std::string>> tables =
      [&]() -> absl::StatusOr<std::vector<std::string>> {
    absl::StatusOr<SqliteStatement> query = SqliteStatement::Prepare(
        db,
        "SELECT name FROM main.sqlite_master WHERE type = 'table' "
        "AND name NOT LIKE 'sqlite%'");
    if (!query.ok()) return query.status();
    std::vector<std::string> names;
    while (true) {
      absl::StatusOr<bool> row = query->Step();
      if (!row.ok()) return row.status();
      if (!*row) return names;
      names.push_back(query->ColumnText(0));
    }
  }();
  if (!tables.ok()) return tables.status();
  if (absl::Status begun = db.Execute("BEGIN"); !begun.ok()) return begun;
  absl::Cleanup end = [&db] { (void)db.Execute("ROLLBACK"); };
  {
    // Both files' snapshots are taken between two commits of a pair, so
    // every instance in the copy has its cloud, and only those.
    std::lock_guard lock(commits_mutex_);
    if (absl::Status pinned = db.Execute(
            "SELECT COUNT(*) FROM main.meta; SELECT COUNT(*) FROM clouds.meta");
        !pinned.ok()) {
      return pinned;
    }
  }
  for (const std::string& table : *tables) {
    if (absl::Status copied = db.Execute(absl::StrCat(
            "INSERT INTO copy.", table, " SELECT * FROM main.", table));
        !copied.ok()) {
      return copied;
    }
  }
  if (absl::Status copied = db.Execute(
          "INSERT INTO copy.clouds SELECT c.id, c.cloud_xyz, c.cloud_rgb "
          "FROM clouds.clouds c JOIN main.instances i ON i.id = c.id "
          "ORDER BY c.id");
      !copied.ok()) {
    return copied;
  }
  absl::StatusOr<int64_t> count =
      Value(db, "SELECT COUNT(*) FROM copy.instances");
  if (!count.ok()) return count.status();
  if (absl::Status committed = db.Execute("COMMIT"); !committed.ok()) {
    return committed;
  }
  std::move(end).Cancel();
  std::error_code error;
  BackupSummary summary;
  summary.instance_count = *count;
  summary.bytes =
      static_cast<int64_t>(std::filesystem::file_size(destination, error));
  return summary;
}

absl::StatusOr<std::optional<std::string>> SqliteMemoryStore::Configuration() {
  absl::StatusOr<SqliteStatement> query = SqliteStatement::Prepare(
      *writer_, "SELECT value FROM main.meta WHERE key = 'configuration'");
  if (!query.ok()) return query.status();
  absl::StatusOr<bool> row = query->Step();
  if (!row.ok()) return row.status();
  if (!*row) return std::optional<std::string>();
  return std::optional<std::string>(query->ColumnText(0));
}

absl::Status SqliteMemoryStore::SetConfiguration(
    const std::string& configuration) {
  absl::StatusOr<SqliteStatement> update = SqliteStatement::Prepare(
      *writer_,
      "INSERT INTO main.meta(key, value) VALUES('configuration', ?1) "
      "ON CONFLICT(key) DO UPDATE SET value = excluded.value");
  if (!update.ok()) return update.status();
  update->BindText(1, configuration);
  return update->Run();
}

absl::StatusOr<InstanceId> SqliteMemoryStore::NextInstanceId() {
  return Value(*writer_,
               "SELECT MAX(COALESCE((SELECT CAST(value AS INTEGER) FROM "
               "main.meta WHERE key = 'next_instance_id'), 1), "
               "COALESCE((SELECT MAX(id) + 1 FROM main.instances), 1))");
}

absl::StatusOr<MemoryVersion> SqliteMemoryStore::LogHead() {
  return Value(*writer_, "SELECT COALESCE(MAX(position), 0) FROM main.changes");
}

absl::StatusOr<MemoryVersion> SqliteMemoryStore::AppendToLog(
    LoggedChange::Kind kind, InstanceId id,
    std::span<const InstanceId> removed) {
  // One writer: the largest position plus one follows commit order.
  absl::StatusOr<SqliteStatement> append = SqliteStatement::Prepare(
      *writer_,
      "INSERT INTO changes(kind, instance_id, removed, origin) "
      "VALUES(?1, ?2, ?3, ?4) RETURNING position");
  if (!append.ok()) return append.status();
  append->BindInt(1, static_cast<int64_t>(kind));
  append->BindInt(2, id);
  append->BindBlob(3, AsBytes(removed));
  append->BindText(4, replica_id_);
  absl::StatusOr<bool> row = append->Step();
  if (!row.ok()) return row.status();
  return append->ColumnInt(0);
}

absl::StatusOr<Inserted> SqliteMemoryStore::CommitInserts(
    std::span<const Insertion> insertions, std::optional<LogRead> then_read) {
  std::lock_guard pair(commits_mutex_);
  // One writer: the next id cannot change before the second commit.
  absl::StatusOr<InstanceId> next_id = NextInstanceId();
  if (!next_id.ok()) return next_id.status();
  std::vector<InstanceId> ids(insertions.size());
  std::iota(ids.begin(), ids.end(), *next_id);
  absl::StatusOr<std::vector<AuditRecord>> audits =
      InsertionAudits(insertions, ids, replica_id_);
  if (!audits.ok()) return audits.status();
  // The clouds first: until the descriptors commit they are orphans, which
  // the next commit overwrites (their ids are given again) or the next
  // open sweeps, never an instance without its cloud.
  if (absl::Status limited = LimitGrowth(); !limited.ok()) return limited;
  {
    absl::StatusOr<SqliteTransaction> transaction =
        SqliteTransaction::Begin(*writer_);
    if (!transaction.ok()) return transaction.status();
    absl::StatusOr<SqliteStatement> insert_cloud = SqliteStatement::Prepare(
        *writer_,
        "INSERT OR REPLACE INTO clouds.clouds(id, cloud_xyz, cloud_rgb) "
        "VALUES(?1, ?2, ?3)");
    if (!insert_cloud.ok()) return insert_cloud.status();
    InstanceId id = *next_id;
    for (const Insertion& insertion : insertions) {
      const PointCloud& cloud = *insertion.cloud;
      insert_cloud->BindInt(1, id++);
      insert_cloud->BindBlob(2, AsBytes(std::span<const float>(cloud.xyz)));
      insert_cloud->BindBlob(3, std::span<const uint8_t>(cloud.rgb));
      if (absl::Status done = insert_cloud->Run(); !done.ok()) return done;
    }
    if (absl::Status committed = transaction->Commit(); !committed.ok()) {
      return committed;
    }
  }
  if (absl::Status limited = LimitGrowth(); !limited.ok()) return limited;
  absl::StatusOr<SqliteTransaction> transaction =
      SqliteTransaction::Begin(*writer_);
  if (!transaction.ok()) return transaction.status();
  absl::StatusOr<SqliteStatement> insert = SqliteStatement::Prepare(
      *writer_,
      "INSERT INTO main.instances(id, label, robot_id, created_unix_micros, "
      "event, shape, color, point_count, track_robot_id, track_session, "
      "track_id, track_stamp) "
      "VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12)");
  if (!insert.ok()) return insert.status();
  absl::StatusOr<SqliteAuditWriter> audit =
      SqliteAuditWriter::Prepare(*writer_);
  if (!audit.ok()) return audit.status();
  Inserted inserted;
  inserted.ids.reserve(insertions.size());
  InstanceId id = *next_id;
  for (size_t i = 0; i < insertions.size(); ++i) {
    const Insertion& insertion = insertions[i];
    const Instance& instance = *insertion.instance;
    insert->BindInt(1, id);
    insert->BindText(2, instance.label);
    insert->BindText(3, instance.provenance.robot_id);
    insert->BindInt(4, instance.provenance.unix_micros);
    insert->BindInt(5, EventCode(instance.provenance.event));
    insert->BindBlob(6, AsBytes(std::span<const float>(instance.view.shape)));
    insert->BindBlob(7, AsBytes(std::span<const float>(instance.view.color)));
    insert->BindInt(8, static_cast<int64_t>(insertion.cloud->size()));
    BindTrack(*insert, 9, instance.provenance.track);
    if (absl::Status done = insert->Run(); !done.ok()) return done;
    absl::StatusOr<MemoryVersion> logged =
        AppendToLog(LoggedChange::Kind::kInsert, id, {});
    if (!logged.ok()) return logged.status();
    if (!audits->empty()) {
      if (absl::Status audited = audit->Append((*audits)[i]); !audited.ok()) {
        return audited;
      }
    }
    if (insertion.answers != nullptr) {
      absl::StatusOr<bool> answered =
          MarkReviewAnswered(*writer_, *insertion.answers, id);
      if (!answered.ok()) return answered.status();
      if (!*answered) return ReviewAnsweredMeanwhile(*insertion.answers);
    }
    inserted.last = *logged;
    inserted.ids.push_back(id++);
  }
  absl::StatusOr<SqliteStatement> bump = SqliteStatement::Prepare(
      *writer_,
      "INSERT INTO main.meta(key, value) VALUES('next_instance_id', ?1) "
      "ON CONFLICT(key) DO UPDATE SET value = excluded.value");
  if (!bump.ok()) return bump.status();
  bump->BindInt(1, id);
  if (absl::Status done = bump->Run(); !done.ok()) return done;
  if (absl::Status committed = transaction->Commit(); !committed.ok()) {
    return committed;
  }
  if (then_read) {
    absl::StatusOr<std::vector<LoggedChange>> log = ReadLog(*then_read);
    if (log.ok()) inserted.log = *std::move(log);
  }
  return inserted;
}

absl::StatusOr<Removal> SqliteMemoryStore::CommitRemoval(
    LoggedChange::Kind kind, std::string_view delete_sql,
    const std::function<void(SqliteStatement&)>& bind, std::string_view missing,
    const Requester& requester) {
  std::lock_guard pair(commits_mutex_);
  Removal removal;
  std::string label;
  {
    absl::StatusOr<SqliteTransaction> transaction =
        SqliteTransaction::Begin(*writer_);
    if (!transaction.ok()) return transaction.status();
    absl::StatusOr<SqliteStatement> remove =
        SqliteStatement::Prepare(*writer_, delete_sql);
    if (!remove.ok()) return remove.status();
    bind(*remove);
    while (true) {
      absl::StatusOr<bool> row = remove->Step();
      if (!row.ok()) return row.status();
      if (!*row) break;
      removal.removed.push_back(remove->ColumnInt(0));
      label = remove->ColumnText(1);
    }
    if (removal.removed.empty()) {
      return absl::NotFoundError(std::string(missing));
    }
    std::sort(removal.removed.begin(), removal.removed.end());
    absl::StatusOr<MemoryVersion> logged =
        AppendToLog(kind, 0, removal.removed);
    if (!logged.ok()) return logged.status();
    removal.version = *logged;
    absl::StatusOr<SqliteAuditWriter> audit_writer =
        SqliteAuditWriter::Prepare(*writer_);
    if (!audit_writer.ok()) return audit_writer.status();
    if (absl::Status audited = audit_writer->Append(RemovalAudit(
            kind, removal, std::move(label), requester, replica_id_));
        !audited.ok()) {
      return audited;
    }
    if (absl::Status committed = transaction->Commit(); !committed.ok()) {
      return committed;
    }
  }
  // Then the clouds. The removal stands whatever happens here: clouds left
  // behind by a failure or a kill are swept at the next open, from the log.
  absl::StatusOr<SqliteTransaction> transaction =
      SqliteTransaction::Begin(*writer_);
  clouds_swept_ = transaction.ok() &&
                  DeleteClouds(removal.removed, removal.version).ok() &&
                  transaction->Commit().ok() && clouds_swept_;
  return removal;
}

absl::StatusOr<Removal> SqliteMemoryStore::CommitDelete(
    InstanceId id, const Requester& requester) {
  return CommitRemoval(
      LoggedChange::Kind::kDelete,
      "DELETE FROM main.instances WHERE id = ?1 RETURNING id, label",
      [id](SqliteStatement& s) { s.BindInt(1, id); },
      absl::StrCat("instance ", id, " does not exist"), requester);
}

absl::StatusOr<Removal> SqliteMemoryStore::CommitForget(
    const std::string& label, const Requester& requester) {
  return CommitRemoval(
      LoggedChange::Kind::kForget,
      "DELETE FROM main.instances WHERE label = ?1 RETURNING id, label",
      [&label](SqliteStatement& s) { s.BindText(1, label); },
      absl::StrCat("category '", label, "' has no instance"), requester);
}

absl::StatusOr<MemoryVersion> SqliteMemoryStore::LoadInstances(
    const std::function<absl::Status(Instance)>& visit) {
  // The writer's lock, held until the readers are done: nothing commits
  // meanwhile, so each reader's own snapshot is this version's.
  absl::StatusOr<SqliteTransaction> snapshot =
      SqliteTransaction::Begin(*writer_);
  if (!snapshot.ok()) return snapshot.status();
  absl::StatusOr<MemoryVersion> version = LogHead();
  if (!version.ok()) return version.status();
  absl::StatusOr<SqliteStatement> bounds = SqliteStatement::Prepare(
      *writer_, "SELECT MIN(id), MAX(id) FROM instances");
  if (!bounds.ok()) return bounds.status();
  if (absl::StatusOr<bool> row = bounds->Step(); !row.ok()) {
    return row.status();
  }
  const InstanceId first = bounds->ColumnInt(0);
  const InstanceId last = bounds->ColumnInt(1);
  if (first > 0) {
    // Equal spans of ids, one reader each (ids are dense but for
    // deletions).
    const InstanceId span = (last - first) / kLoadReaders + 1;
    LoadQueue queue(kLoadReaders);
    std::vector<std::thread> readers;
    for (int r = 0; r < kLoadReaders; ++r) {
      readers.emplace_back([&, r] {
        const InstanceId from = first + r * span;
        queue.Finish(
            ReadInstances(from, std::min(last, from + span - 1), queue));
      });
    }
    absl::Status visited;
    while (visited.ok()) {
      std::optional<std::vector<Instance>> chunk = queue.Pop();
      if (!chunk) break;
      for (Instance& instance : *chunk) {
        visited = visit(std::move(instance));
        if (!visited.ok()) break;
      }
    }
    queue.Stop();
    for (std::thread& reader : readers) reader.join();
    if (!visited.ok()) return visited;
    if (absl::Status read = queue.error(); !read.ok()) return read;
  }
  if (absl::Status done = snapshot->Commit(); !done.ok()) return done;
  return version;
}

absl::Status SqliteMemoryStore::ReadInstances(InstanceId from, InstanceId to,
                                              LoadQueue& queue) const {
  absl::StatusOr<std::unique_ptr<SqliteDatabase>> db =
      SqliteDatabase::Open(path_, /*create=*/false);
  if (!db.ok()) return db.status();
  absl::StatusOr<SqliteStatement> query = SqliteStatement::Prepare(
      **db,
      "SELECT id, label, robot_id, created_unix_micros, event, shape, color "
      "FROM instances WHERE id BETWEEN ?1 AND ?2 ORDER BY id");
  if (!query.ok()) return query.status();
  query->BindInt(1, from);
  query->BindInt(2, to);
  std::vector<Instance> chunk;
  while (true) {
    absl::StatusOr<bool> row = query->Step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    absl::StatusOr<Instance> instance = InstanceFromRow(*query, 0);
    if (!instance.ok()) {
      return absl::Status(instance.status().code(),
                          absl::StrCat("instance ", query->ColumnInt(0), ": ",
                                       instance.status().message()));
    }
    chunk.push_back(*std::move(instance));
    if (chunk.size() == LoadQueue::kChunk) {
      if (!queue.Push(std::move(chunk))) return absl::OkStatus();
      chunk.clear();
    }
  }
  if (!chunk.empty()) queue.Push(std::move(chunk));
  return absl::OkStatus();
}

absl::StatusOr<std::vector<LoggedChange>> SqliteMemoryStore::ReadLog(
    const LogRead& read) {
  absl::StatusOr<SqliteStatement> query = SqliteStatement::Prepare(
      *writer_,
      "SELECT c.position, c.kind, c.removed, i.id, i.label, i.robot_id, "
      "i.created_unix_micros, i.event, i.shape, i.color FROM changes c "
      "LEFT JOIN instances i ON c.kind = 0 AND i.id = c.instance_id "
      "AND (?3 = '' OR c.origin <> ?3) "
      "WHERE c.position > ?1 ORDER BY c.position LIMIT ?2");
  if (!query.ok()) return query.status();
  query->BindInt(1, read.after);
  query->BindInt(2, read.limit);
  query->BindText(3, read.with_own_instances ? std::string() : replica_id_);
  std::vector<LoggedChange> changes;
  while (true) {
    absl::StatusOr<bool> row = query->Step();
    if (!row.ok()) return row.status();
    if (!*row) return changes;
    LoggedChange change;
    change.version = query->ColumnInt(0);
    absl::StatusOr<LoggedChange::Kind> kind =
        ChangeKindFromCode(query->ColumnInt(1));
    if (!kind.ok()) return kind.status();
    change.kind = *kind;
    absl::StatusOr<std::vector<InstanceId>> removed =
        FromBytes<InstanceId>(query->ColumnBlob(2), "removed");
    if (!removed.ok()) return removed.status();
    change.removed = *std::move(removed);
    if (query->ColumnInt(3) != 0) {
      absl::StatusOr<Instance> instance = InstanceFromRow(*query, 3);
      if (!instance.ok()) return instance.status();
      change.inserted = *std::move(instance);
    }
    changes.push_back(std::move(change));
  }
}

absl::StatusOr<InstanceId> SqliteMemoryStore::Export(
    const std::function<absl::Status(Instance, PointCloud)>& visit) {
  absl::StatusOr<SqliteStatement> query = SqliteStatement::Prepare(
      *writer_,
      "SELECT i.id, label, robot_id, created_unix_micros, event, shape, "
      "color, cloud_xyz, cloud_rgb, track_robot_id, track_session, track_id, "
      "track_stamp "
      "FROM main.instances i JOIN clouds.clouds c ON c.id = i.id "
      "ORDER BY i.id");
  if (!query.ok()) return query.status();
  while (true) {
    absl::StatusOr<bool> row = query->Step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    absl::StatusOr<Instance> instance = InstanceFromRow(*query, 0);
    if (!instance.ok()) return instance.status();
    instance->provenance.track = ReadTrack(*query, 9);
    absl::StatusOr<PointCloud> cloud =
        DecodeCloud(query->ColumnBlob(7), query->ColumnBlob(8));
    if (!cloud.ok()) return cloud.status();
    if (absl::Status visited = visit(*std::move(instance), *std::move(cloud));
        !visited.ok()) {
      return visited;
    }
  }
  return NextInstanceId();
}

absl::Status SqliteMemoryStore::RegisterReplica(const std::string& address) {
  std::lock_guard lock(replicas_mutex_);
  replicas_[replica_id_] = address;
  return absl::OkStatus();
}

absl::StatusOr<std::string> SqliteMemoryStore::ReplicaAddress(
    const std::string& replica_id) {
  std::lock_guard lock(replicas_mutex_);
  auto it = replicas_.find(replica_id);
  if (it == replicas_.end()) {
    return absl::NotFoundError(
        absl::StrCat("replica '", replica_id.substr(0, 64), "' is unknown"));
  }
  return it->second;
}

absl::StatusOr<bool> SqliteMemoryStore::WaitForChange(
    std::chrono::milliseconds timeout) {
  std::this_thread::sleep_for(timeout);
  return false;
}

absl::Status SqliteMemoryStore::LoadClouds(
    const std::function<absl::Status(InstanceId, PointCloud)>& visit) {
  absl::StatusOr<SqliteStatement> query = SqliteStatement::Prepare(
      *writer_,
      "SELECT c.id, cloud_xyz, cloud_rgb FROM clouds.clouds c "
      "JOIN main.instances i ON i.id = c.id ORDER BY c.id");
  if (!query.ok()) return query.status();
  while (true) {
    absl::StatusOr<bool> row = query->Step();
    if (!row.ok()) return row.status();
    if (!*row) return absl::OkStatus();
    absl::StatusOr<PointCloud> cloud =
        DecodeCloud(query->ColumnBlob(1), query->ColumnBlob(2));
    if (!cloud.ok()) return cloud.status();
    if (absl::Status visited = visit(query->ColumnInt(0), *std::move(cloud));
        !visited.ok()) {
      return visited;
    }
  }
}

absl::Status SqliteMemoryStore::UpdateViews(
    std::span<const std::pair<InstanceId, ObjectView>> views,
    const std::string& configuration, const Requester& requester) {
  absl::StatusOr<SqliteTransaction> transaction =
      SqliteTransaction::Begin(*writer_);
  if (!transaction.ok()) return transaction.status();
  absl::StatusOr<SqliteStatement> update = SqliteStatement::Prepare(
      *writer_, "UPDATE instances SET shape = ?2, color = ?3 WHERE id = ?1");
  if (!update.ok()) return update.status();
  for (const auto& [id, view] : views) {
    update->BindInt(1, id);
    update->BindBlob(2, AsBytes(std::span<const float>(view.shape)));
    update->BindBlob(3, AsBytes(std::span<const float>(view.color)));
    if (absl::Status done = update->Run(); !done.ok()) return done;
  }
  if (absl::Status saved = SetConfiguration(configuration); !saved.ok()) {
    return saved;
  }
  absl::StatusOr<SqliteAuditWriter> audit_writer =
      SqliteAuditWriter::Prepare(*writer_);
  if (!audit_writer.ok()) return audit_writer.status();
  if (absl::Status audited = audit_writer->Append(
          RedescribeAudit(views.size(), requester, replica_id_));
      !audited.ok()) {
    return audited;
  }
  return transaction->Commit();
}

absl::StatusOr<std::vector<InstanceRecord>> SqliteMemoryStore::List(
    const InstanceFilter& filter, InstanceId after_id, int limit) {
  std::lock_guard lock(reader_mutex_);
  absl::StatusOr<SqliteStatement> query = SqliteStatement::Prepare(
      *reader_,
      "SELECT id, label, robot_id, created_unix_micros, event, point_count, "
      "track_robot_id, track_session, track_id, track_stamp "
      "FROM instances WHERE id > ?1 AND (?2 = '' OR label = ?2) "
      "AND (?3 = '' OR robot_id = ?3) AND (?5 = 0 OR id = ?5) "
      "ORDER BY id LIMIT ?4");
  if (!query.ok()) return query.status();
  query->BindInt(1, after_id);
  query->BindText(2, filter.category);
  query->BindText(3, filter.robot_id);
  query->BindInt(4, limit);
  query->BindInt(5, filter.id);
  std::vector<InstanceRecord> records;
  while (true) {
    absl::StatusOr<bool> row = query->Step();
    if (!row.ok()) return row.status();
    if (!*row) return records;
    InstanceRecord record;
    record.id = query->ColumnInt(0);
    record.label = query->ColumnText(1);
    absl::StatusOr<Provenance> provenance = ReadProvenance(*query, 2);
    if (!provenance.ok()) return provenance.status();
    record.provenance = *std::move(provenance);
    record.provenance.track = ReadTrack(*query, 6);
    record.point_count = query->ColumnInt(5);
    records.push_back(std::move(record));
  }
}

absl::StatusOr<PointCloud> SqliteMemoryStore::Cloud(InstanceId id) {
  std::lock_guard lock(reader_mutex_);
  absl::StatusOr<SqliteStatement> query = SqliteStatement::Prepare(
      *reader_,
      "SELECT c.id IS NOT NULL, cloud_xyz, cloud_rgb FROM main.instances i "
      "LEFT JOIN clouds.clouds c ON c.id = i.id WHERE i.id = ?1");
  if (!query.ok()) return query.status();
  query->BindInt(1, id);
  absl::StatusOr<bool> row = query->Step();
  if (!row.ok()) return row.status();
  if (!*row) {
    return absl::NotFoundError(
        absl::StrCat("instance ", id, " does not exist"));
  }
  // Every instance's cloud is committed before it: only a damaged file
  // loses one.
  if (query->ColumnInt(0) == 0) {
    return absl::FailedPreconditionError(
        absl::StrCat("instance ", id, " has no cloud in ", clouds_path_,
                     " (the database file is corrupt)"));
  }
  return DecodeCloud(query->ColumnBlob(1), query->ColumnBlob(2));
}

absl::Status SqliteMemoryStore::Close() {
  // Every removal's clouds are gone by now (the writer has stopped), so the
  // next open need not read the log for them.
  if (clouds_swept_) {
    std::lock_guard pair(commits_mutex_);
    absl::StatusOr<MemoryVersion> head = LogHead();
    if (!head.ok()) return head.status();
    absl::StatusOr<SqliteTransaction> transaction =
        SqliteTransaction::Begin(*writer_);
    if (!transaction.ok()) return transaction.status();
    if (absl::Status done = DeleteClouds({}, *head); !done.ok()) return done;
    if (absl::Status committed = transaction->Commit(); !committed.ok()) {
      return committed;
    }
  }
  return writer_->Execute("PRAGMA wal_checkpoint(TRUNCATE)");
}

}  // namespace objmem::storage
