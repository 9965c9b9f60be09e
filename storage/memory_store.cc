#include "storage/memory_store.h"

#include <algorithm>
#include <cstring>
#include <filesystem>

#include "absl/strings/str_cat.h"

namespace objmem::storage {
namespace {

// Forward migrations: kMigrations[v] takes a database from user_version v to
// v + 1.
constexpr const char* kMigrations[] = {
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
    "  color BLOB NOT NULL,"     // float32[3]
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
};
static_assert(std::size(kMigrations) == MemoryStore::kSchemaVersion);

template <typename T>
std::span<const uint8_t> Bytes(std::span<const T> values) {
  return {reinterpret_cast<const uint8_t*>(values.data()),
          values.size() * sizeof(T)};
}

template <typename T>
absl::StatusOr<std::vector<T>> FromBytes(std::span<const uint8_t> bytes,
                                         std::string_view column) {
  if (bytes.size() % sizeof(T) != 0) {
    return absl::FailedPreconditionError(absl::StrCat(
        "column ", std::string(column), " has ", bytes.size(),
        " bytes, not a multiple of ", sizeof(T), " (corrupt database)"));
  }
  std::vector<T> values(bytes.size() / sizeof(T));
  if (!bytes.empty()) std::memcpy(values.data(), bytes.data(), bytes.size());
  return values;
}

absl::StatusOr<int64_t> UserVersion(SqliteDatabase& db) {
  absl::StatusOr<SqliteStatement> query =
      SqliteStatement::Prepare(db, "PRAGMA user_version");
  if (!query.ok()) return query.status();
  absl::StatusOr<bool> row = query->Step();
  if (!row.ok()) return row.status();
  return query->ColumnInt(0);
}

absl::Status Migrate(SqliteDatabase& db) {
  absl::StatusOr<int64_t> version = UserVersion(db);
  if (!version.ok()) return version.status();
  if (*version > MemoryStore::kSchemaVersion) {
    return absl::FailedPreconditionError(absl::StrCat(
        "database schema version ", *version, " is newer than this server's ",
        MemoryStore::kSchemaVersion, "; upgrade objmem-server"));
  }
  for (int64_t v = *version; v < MemoryStore::kSchemaVersion; ++v) {
    absl::StatusOr<SqliteTransaction> transaction =
        SqliteTransaction::Begin(db);
    if (!transaction.ok()) return transaction.status();
    if (absl::Status applied = db.Execute(kMigrations[v]); !applied.ok()) {
      return applied;
    }
    if (absl::Status bumped =
            db.Execute(absl::StrCat("PRAGMA user_version = ", v + 1));
        !bumped.ok()) {
      return bumped;
    }
    if (absl::Status committed = transaction->Commit(); !committed.ok()) {
      return committed;
    }
  }
  return absl::OkStatus();
}

Provenance ReadProvenance(const SqliteStatement& row, int first_column) {
  Provenance provenance;
  provenance.robot_id = row.ColumnText(first_column);
  provenance.unix_micros = row.ColumnInt(first_column + 1);
  provenance.event = row.ColumnInt(first_column + 2) == 1
                         ? LearningEvent::kCorrect
                         : LearningEvent::kTeach;
  return provenance;
}

}  // namespace

absl::StatusOr<std::unique_ptr<MemoryStore>> MemoryStore::Open(
    const std::string& data_dir, int64_t max_bytes) {
  std::error_code error;
  std::filesystem::create_directories(data_dir, error);
  if (error) {
    return absl::InternalError(absl::StrCat("cannot create data directory ",
                                            data_dir, ": ", error.message()));
  }
  const std::string path =
      (std::filesystem::path(data_dir) / kFileName).string();
  absl::StatusOr<std::unique_ptr<SqliteDatabase>> writer =
      SqliteDatabase::Open(path, /*create=*/true);
  if (!writer.ok()) return writer.status();
  // journal_mode=WAL lets readers run beside the writer; synchronous=FULL
  // fsyncs the WAL at every commit, so an acknowledged write survives power
  // loss (NORMAL would only survive a process crash).
  if (absl::Status pragmas = (*writer)->Execute(
          "PRAGMA journal_mode = WAL; PRAGMA synchronous = FULL;"
          "PRAGMA foreign_keys = ON;");
      !pragmas.ok()) {
    return pragmas;
  }
  if (absl::Status migrated = Migrate(**writer); !migrated.ok()) {
    return migrated;
  }
  if (max_bytes > 0) {
    // In pages of SQLite's default 4,096 bytes; SQLite never sets the limit
    // below what the file already holds.
    if (absl::Status limited = (*writer)->Execute(
            absl::StrCat("PRAGMA max_page_count = ",
                         std::max<int64_t>(2, max_bytes / 4096)));
        !limited.ok()) {
      return limited;
    }
  }
  absl::StatusOr<std::unique_ptr<SqliteDatabase>> reader =
      SqliteDatabase::Open(path, /*create=*/false);
  if (!reader.ok()) return reader.status();
  return std::unique_ptr<MemoryStore>(
      new MemoryStore(path, *std::move(writer), *std::move(reader)));
}

absl::StatusOr<MemoryStore::BackupSummary> MemoryStore::Backup(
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
    if (fs::equivalent(target, fs::path(path_), error)) {
      return absl::InvalidArgumentError(absl::StrCat(
          "backup destination ", destination, " is the live database itself"));
    }
    return absl::AlreadyExistsError(absl::StrCat(
        "backup destination ", destination, " exists; choose a new file"));
  }
  absl::StatusOr<std::unique_ptr<SqliteDatabase>> source =
      SqliteDatabase::Open(path_, /*create=*/false);
  if (!source.ok()) return source.status();
  absl::StatusOr<std::unique_ptr<SqliteDatabase>> copy =
      SqliteDatabase::Open(destination, /*create=*/true);
  if (!copy.ok()) return copy.status();
  if (absl::Status failed = (*source)->BackupTo(**copy); !failed.ok()) {
    copy->reset();
    fs::remove(target, error);
    return failed;
  }
  // The copy keeps the live database's WAL mode; check it opens whole.
  absl::StatusOr<SqliteStatement> count =
      SqliteStatement::Prepare(**copy, "SELECT COUNT(*) FROM instances");
  if (!count.ok()) return count.status();
  absl::StatusOr<bool> row = count->Step();
  if (!row.ok()) return row.status();
  BackupSummary summary;
  summary.instance_count = count->ColumnInt(0);
  summary.bytes = static_cast<int64_t>(fs::file_size(target, error));
  return summary;
}

absl::StatusOr<std::optional<std::string>> MemoryStore::Configuration() {
  absl::StatusOr<SqliteStatement> query = SqliteStatement::Prepare(
      *writer_, "SELECT value FROM meta WHERE key = 'configuration'");
  if (!query.ok()) return query.status();
  absl::StatusOr<bool> row = query->Step();
  if (!row.ok()) return row.status();
  if (!*row) return std::optional<std::string>();
  return std::optional<std::string>(query->ColumnText(0));
}

absl::Status MemoryStore::SetConfiguration(const std::string& configuration) {
  absl::StatusOr<SqliteStatement> update = SqliteStatement::Prepare(
      *writer_,
      "INSERT INTO meta(key, value) VALUES('configuration', ?1) "
      "ON CONFLICT(key) DO UPDATE SET value = excluded.value");
  if (!update.ok()) return update.status();
  update->BindText(1, configuration);
  return update->Run();
}

absl::StatusOr<InstanceId> MemoryStore::NextInstanceId() {
  absl::StatusOr<SqliteStatement> query =
      SqliteStatement::Prepare(*writer_,
                               "SELECT MAX(COALESCE((SELECT CAST(value AS "
                               "INTEGER) FROM meta WHERE key = "
                               "'next_instance_id'), 1), COALESCE((SELECT "
                               "MAX(id) + 1 FROM instances), 1))");
  if (!query.ok()) return query.status();
  absl::StatusOr<bool> row = query->Step();
  if (!row.ok()) return row.status();
  return query->ColumnInt(0);
}

absl::Status MemoryStore::Commit(std::span<const MemoryChange> changes) {
  absl::StatusOr<SqliteTransaction> transaction =
      SqliteTransaction::Begin(*writer_);
  if (!transaction.ok()) return transaction.status();
  absl::StatusOr<SqliteStatement> insert = SqliteStatement::Prepare(
      *writer_,
      "INSERT INTO instances(id, label, robot_id, created_unix_micros, event, "
      "shape, color, point_count, cloud_xyz, cloud_rgb) "
      "VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)");
  if (!insert.ok()) return insert.status();
  absl::StatusOr<SqliteStatement> remove =
      SqliteStatement::Prepare(*writer_, "DELETE FROM instances WHERE id = ?1");
  if (!remove.ok()) return remove.status();
  absl::StatusOr<SqliteStatement> forget = SqliteStatement::Prepare(
      *writer_, "DELETE FROM instances WHERE label = ?1");
  if (!forget.ok()) return forget.status();

  InstanceId next_id = 0;
  for (const MemoryChange& change : changes) {
    absl::Status done;
    switch (change.kind) {
      case MemoryChange::Kind::kInsert: {
        const Instance& instance = *change.instance;
        const PointCloud& cloud = *change.cloud;
        insert->BindInt(1, instance.id);
        insert->BindText(2, instance.label);
        insert->BindText(3, instance.provenance.robot_id);
        insert->BindInt(4, instance.provenance.unix_micros);
        insert->BindInt(5,
                        instance.provenance.event == LearningEvent::kCorrect);
        insert->BindBlob(6, Bytes(std::span<const float>(instance.view.shape)));
        insert->BindBlob(7, Bytes(std::span<const float>(instance.view.color)));
        insert->BindInt(8, static_cast<int64_t>(cloud.size()));
        insert->BindBlob(9, Bytes(std::span<const float>(cloud.xyz)));
        insert->BindBlob(10, std::span<const uint8_t>(cloud.rgb));
        done = insert->Run();
        next_id = std::max(next_id, instance.id + 1);
        break;
      }
      case MemoryChange::Kind::kDelete:
        remove->BindInt(1, change.id);
        done = remove->Run();
        break;
      case MemoryChange::Kind::kForget:
        forget->BindText(1, change.label);
        done = forget->Run();
        break;
    }
    if (!done.ok()) return done;
  }
  if (next_id != 0) {
    absl::StatusOr<SqliteStatement> bump = SqliteStatement::Prepare(
        *writer_,
        "INSERT INTO meta(key, value) VALUES('next_instance_id', ?1) "
        "ON CONFLICT(key) DO UPDATE SET value = MAX(CAST(value AS INTEGER), "
        "CAST(excluded.value AS INTEGER))");
    if (!bump.ok()) return bump.status();
    bump->BindInt(1, next_id);
    if (absl::Status done = bump->Run(); !done.ok()) return done;
  }
  return transaction->Commit();
}

absl::Status MemoryStore::LoadInstances(
    const std::function<absl::Status(Instance)>& visit) {
  absl::StatusOr<SqliteStatement> query = SqliteStatement::Prepare(
      *writer_,
      "SELECT id, label, robot_id, created_unix_micros, event, shape, color "
      "FROM instances ORDER BY id");
  if (!query.ok()) return query.status();
  while (true) {
    absl::StatusOr<bool> row = query->Step();
    if (!row.ok()) return row.status();
    if (!*row) return absl::OkStatus();
    Instance instance;
    instance.id = query->ColumnInt(0);
    instance.label = query->ColumnText(1);
    instance.provenance = ReadProvenance(*query, 2);
    absl::StatusOr<std::vector<float>> shape =
        FromBytes<float>(query->ColumnBlob(5), "shape");
    if (!shape.ok()) return shape.status();
    absl::StatusOr<std::vector<float>> color =
        FromBytes<float>(query->ColumnBlob(6), "color");
    if (!color.ok()) return color.status();
    if (color->size() != 3) {
      return absl::FailedPreconditionError(
          absl::StrCat("instance ", instance.id, " has ", color->size(),
                       " colour values, not 3 (corrupt database)"));
    }
    instance.view.shape = *std::move(shape);
    std::copy(color->begin(), color->end(), instance.view.color.begin());
    if (absl::Status visited = visit(std::move(instance)); !visited.ok()) {
      return visited;
    }
  }
}

absl::Status MemoryStore::LoadClouds(
    const std::function<absl::Status(InstanceId, PointCloud)>& visit) {
  absl::StatusOr<SqliteStatement> query = SqliteStatement::Prepare(
      *writer_, "SELECT id, cloud_xyz, cloud_rgb FROM instances ORDER BY id");
  if (!query.ok()) return query.status();
  while (true) {
    absl::StatusOr<bool> row = query->Step();
    if (!row.ok()) return row.status();
    if (!*row) return absl::OkStatus();
    absl::StatusOr<std::vector<float>> xyz =
        FromBytes<float>(query->ColumnBlob(1), "cloud_xyz");
    if (!xyz.ok()) return xyz.status();
    const std::span<const uint8_t> rgb = query->ColumnBlob(2);
    PointCloud cloud{*std::move(xyz),
                     std::vector<uint8_t>(rgb.begin(), rgb.end())};
    if (absl::Status visited = visit(query->ColumnInt(0), std::move(cloud));
        !visited.ok()) {
      return visited;
    }
  }
}

absl::Status MemoryStore::UpdateViews(
    std::span<const std::pair<InstanceId, ObjectView>> views,
    const std::string& configuration) {
  absl::StatusOr<SqliteTransaction> transaction =
      SqliteTransaction::Begin(*writer_);
  if (!transaction.ok()) return transaction.status();
  absl::StatusOr<SqliteStatement> update = SqliteStatement::Prepare(
      *writer_, "UPDATE instances SET shape = ?2, color = ?3 WHERE id = ?1");
  if (!update.ok()) return update.status();
  for (const auto& [id, view] : views) {
    update->BindInt(1, id);
    update->BindBlob(2, Bytes(std::span<const float>(view.shape)));
    update->BindBlob(3, Bytes(std::span<const float>(view.color)));
    if (absl::Status done = update->Run(); !done.ok()) return done;
  }
  if (absl::Status saved = SetConfiguration(configuration); !saved.ok()) {
    return saved;
  }
  return transaction->Commit();
}

absl::StatusOr<std::vector<InstanceRecord>> MemoryStore::List(
    const InstanceFilter& filter, InstanceId after_id, int limit) {
  std::lock_guard lock(reader_mutex_);
  absl::StatusOr<SqliteStatement> query = SqliteStatement::Prepare(
      *reader_,
      "SELECT id, label, robot_id, created_unix_micros, event, point_count "
      "FROM instances WHERE id > ?1 AND (?2 = '' OR label = ?2) "
      "AND (?3 = '' OR robot_id = ?3) ORDER BY id LIMIT ?4");
  if (!query.ok()) return query.status();
  query->BindInt(1, after_id);
  query->BindText(2, filter.category);
  query->BindText(3, filter.robot_id);
  query->BindInt(4, limit);
  std::vector<InstanceRecord> records;
  while (true) {
    absl::StatusOr<bool> row = query->Step();
    if (!row.ok()) return row.status();
    if (!*row) return records;
    InstanceRecord record;
    record.id = query->ColumnInt(0);
    record.label = query->ColumnText(1);
    record.provenance = ReadProvenance(*query, 2);
    record.point_count = query->ColumnInt(5);
    records.push_back(std::move(record));
  }
}

absl::StatusOr<int64_t> MemoryStore::PointCount(InstanceId id) {
  std::lock_guard lock(reader_mutex_);
  absl::StatusOr<SqliteStatement> query = SqliteStatement::Prepare(
      *reader_, "SELECT point_count FROM instances WHERE id = ?1");
  if (!query.ok()) return query.status();
  query->BindInt(1, id);
  absl::StatusOr<bool> row = query->Step();
  if (!row.ok()) return row.status();
  if (!*row)
    return absl::NotFoundError(
        absl::StrCat("instance ", id, " does not exist"));
  return query->ColumnInt(0);
}

absl::Status MemoryStore::Checkpoint() {
  return writer_->Execute("PRAGMA wal_checkpoint(TRUNCATE)");
}

}  // namespace objmem::storage
