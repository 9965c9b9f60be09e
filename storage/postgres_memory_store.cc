#include "storage/postgres_memory_store.h"

#include <algorithm>
#include <span>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "storage/instance_codec.h"
#include "storage/postgres_audit_trail.h"
#include "storage/postgres_review_queue.h"

namespace objmem::storage {
namespace {

// Ids drawn from the sequence at once: a round trip of its own, so rare
// enough to stay out of a teach's p99 (a restart leaves the rest unused:
// ids are 64 bits).
constexpr size_t kIdBlock = 4096;

// Rows of one INSERT: 8,000 parameters, of the 65,535 PostgreSQL takes.
constexpr size_t kRowsPerInsert = 1000;
// The parameters' types of a row of instances, and of clouds.
constexpr const char* kInstanceTypes[] = {"::bigint", "",           "",
                                          "::bigint", "::smallint", "::bytea",
                                          "::bytea",  "::integer"};
constexpr const char* kCloudTypes[] = {"::bigint", "::bytea", "::bytea"};

// " VALUES ($1::bigint, $2, ...), (...)" for `rows` rows of these types.
std::string Values(size_t rows, std::span<const char* const> types) {
  std::string sql = " VALUES ";
  for (size_t row = 0; row < rows; ++row) {
    absl::StrAppend(&sql, row == 0 ? "(" : ", (");
    for (size_t column = 0; column < types.size(); ++column) {
      absl::StrAppend(&sql, column == 0 ? "$" : ", $",
                      row * types.size() + column + 1, types[column]);
    }
    absl::StrAppend(&sql, ")");
  }
  return sql;
}

// Any advisory lock key of ours: "objm".
constexpr int64_t kSchemaLock = 0x6f626a6d;

// Schema upgrades: kSchemaUpgrades[v] takes the schema from version v to
// v + 1 (version 0: no objmem table yet). The layout follows SQLite's.
constexpr const char* kSchemaUpgrades[] = {
    // 0 -> 1
    "CREATE TABLE instances ("
    "  id bigint PRIMARY KEY,"
    "  label text NOT NULL,"
    "  robot_id text NOT NULL,"
    "  created_unix_micros bigint NOT NULL,"
    "  event smallint NOT NULL,"  // 0 teach, 1 correct
    "  shape bytea NOT NULL,"     // float32[], little-endian
    "  color bytea NOT NULL,"     // float32[ColorDescriptorSize]
    "  point_count integer NOT NULL,"
    "  cloud_xyz bytea NOT NULL,"   // float32[3 * point_count]
    "  cloud_rgb bytea NOT NULL);"  // uint8[3 * point_count] or empty
    "CREATE INDEX instances_by_label ON instances(label, id);"
    "CREATE INDEX instances_by_robot ON instances(robot_id, id);"
    // Floats hardly compress: spare the CPU of trying.
    "ALTER TABLE instances ALTER COLUMN shape SET STORAGE EXTERNAL,"
    "  ALTER COLUMN cloud_xyz SET STORAGE EXTERNAL,"
    "  ALTER COLUMN cloud_rgb SET STORAGE EXTERNAL;"
    "CREATE SEQUENCE instance_ids;"
    "CREATE TABLE changes ("
    "  position bigint PRIMARY KEY,"
    "  kind smallint NOT NULL,"       // LoggedChange::Kind
    "  instance_id bigint NOT NULL,"  // kInsert: the new instance
    "  origin text NOT NULL,"         // the replica that committed it
    "  removed bytea NOT NULL);"      // int64[] a delete or forget removed
    "CREATE TABLE log_head ("
    "  singleton boolean PRIMARY KEY CHECK (singleton),"
    "  position bigint NOT NULL);"
    "INSERT INTO log_head VALUES (true, 0);"
    "CREATE TABLE tokens ("
    "  sha256 text PRIMARY KEY,"
    "  robot_id text NOT NULL,"
    "  role text NOT NULL,"
    "  created_unix_micros bigint NOT NULL);"
    "CREATE INDEX tokens_by_robot ON tokens(robot_id);"
    "INSERT INTO meta VALUES ('tokens_version', '0');"
    "CREATE TABLE replicas ("
    "  replica_id text PRIMARY KEY,"
    "  address text NOT NULL,"
    "  registered timestamptz NOT NULL DEFAULT now());",
    // 1 -> 2: the raw clouds in a table of their own, as in SQLite's schema
    // 4: the descriptors' TOAST chunks lay between the clouds', so loading
    // them read the whole TOAST table. The tables are copied, descriptors
    // first, and the old one dropped, which frees its files.
    "CREATE TABLE descriptors ("
    "  id bigint PRIMARY KEY,"
    "  label text NOT NULL,"
    "  robot_id text NOT NULL,"
    "  created_unix_micros bigint NOT NULL,"
    "  event smallint NOT NULL,"
    "  shape bytea NOT NULL,"
    "  color bytea NOT NULL,"
    "  point_count integer NOT NULL);"
    "ALTER TABLE descriptors ALTER COLUMN shape SET STORAGE EXTERNAL;"
    "INSERT INTO descriptors SELECT id, label, robot_id, created_unix_micros,"
    "  event, shape, color, point_count FROM instances ORDER BY id;"
    "CREATE TABLE clouds ("
    "  id bigint PRIMARY KEY REFERENCES descriptors(id) ON DELETE CASCADE,"
    "  cloud_xyz bytea NOT NULL,"   // float32[3 * point_count]
    "  cloud_rgb bytea NOT NULL);"  // uint8[3 * point_count] or empty
    "ALTER TABLE clouds ALTER COLUMN cloud_xyz SET STORAGE EXTERNAL,"
    "  ALTER COLUMN cloud_rgb SET STORAGE EXTERNAL;"
    "INSERT INTO clouds SELECT id, cloud_xyz, cloud_rgb FROM instances"
    "  ORDER BY id;"
    "DROP TABLE instances;"
    "ALTER TABLE descriptors RENAME TO instances;"
    "ALTER INDEX descriptors_pkey RENAME TO instances_pkey;"
    "CREATE INDEX instances_by_label ON instances(label, id);"
    "CREATE INDEX instances_by_robot ON instances(robot_id, id);",
    // 2 -> 3: where tracked objects were last seen (SightingStore), the
    // fleet's.
    "CREATE TABLE sightings ("
    "  robot_id text NOT NULL,"
    "  session text NOT NULL,"
    "  session_opened_unix_micros bigint NOT NULL,"
    "  track_id bigint NOT NULL,"
    "  label text NOT NULL,"
    "  frame text NOT NULL,"
    "  first_seen_unix_micros bigint NOT NULL,"
    "  last_seen_unix_micros bigint NOT NULL,"
    "  state bytea NOT NULL,"  // float64[SightingStore::kStateValues]
    "  PRIMARY KEY (robot_id, session, session_opened_unix_micros,"
    "    track_id));"
    "CREATE INDEX sightings_by_label ON sightings(label,"
    "  last_seen_unix_micros);"
    "CREATE INDEX sightings_by_time ON sightings(last_seen_unix_micros);",
    // 3 -> 4: when each token was last used (TokenStore), to the minute,
    // and when it expires (0: never).
    "ALTER TABLE tokens ADD COLUMN last_used_unix_micros bigint NOT NULL "
    "  DEFAULT 0,"
    "  ADD COLUMN expires_unix_micros bigint NOT NULL DEFAULT 0;",
    // 4 -> 5: who asked for each change (AuditTrail), the fleet's; one
    // index beside the table, as in SQLite's schema 8.
    "CREATE TABLE audit ("
    "  id bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,"
    "  unix_micros bigint NOT NULL,"
    "  robot_id text NOT NULL,"
    "  token_id text NOT NULL,"
    "  replica_id text NOT NULL,"
    "  action smallint NOT NULL,"  // AuditAction
    "  target text NOT NULL,"
    "  role text NOT NULL,"
    "  instance_id bigint NOT NULL,"
    "  count bigint NOT NULL,"
    "  memory_version bigint NOT NULL);"
    "CREATE INDEX audit_by_robot ON audit(robot_id, id);",
    // 5 -> 6: the answers to review (ReviewQueue), the fleet's, each with
    // its view.
    kPostgresReviewTable,
    // 6 -> 7: a token's own limits (CallLimits, TokenStore::LimitColumns).
    "ALTER TABLE tokens ADD COLUMN max_calls_in_flight bigint NOT NULL "
    "  DEFAULT -1,"
    "  ADD COLUMN max_millicalls_per_second bigint NOT NULL DEFAULT -1;",
    // 7 -> 8: where a view stored by a Correct of a track was seen
    // (Provenance::track); NULL for every other instance.
    "ALTER TABLE instances ADD COLUMN track_robot_id text,"
    "  ADD COLUMN track_session text,"
    "  ADD COLUMN track_id bigint,"
    "  ADD COLUMN track_stamp double precision;",
};
static_assert(std::size(kSchemaUpgrades) ==
              PostgresMemoryStore::kSchemaVersion);

// The log after a position, each insert with its instance when still
// stored and committed by another replica than $3 (the reader applied its
// own at once). The LATERAL subquery, fenced by OFFSET 0, looks each instance
// up by its key: otherwise the planner may flatten it and hash-join every
// instance (40 ms at 13,000 instances instead of 1 ms).
constexpr std::string_view kLogQuery =
    "SELECT c.position, c.kind, c.removed, i.id, i.label, i.robot_id, "
    "i.created_unix_micros, i.event, i.shape, i.color "
    "FROM (SELECT * FROM changes WHERE position > $1 ORDER BY position "
    "LIMIT $2) c LEFT JOIN LATERAL (SELECT * FROM instances "
    "WHERE c.kind = 0 AND id = c.instance_id AND ($3 = '' OR c.origin <> $3) "
    "OFFSET 0) i ON true "
    "ORDER BY c.position";

absl::Status UpgradeSchema(PostgresConnection& db) {
  return InPostgresTransaction(db, [&]() -> absl::Status {
    if (absl::Status locked = db.Execute(
            absl::StrCat("SELECT pg_advisory_xact_lock(", kSchemaLock,
                         ");"
                         "CREATE TABLE IF NOT EXISTS meta ("
                         "  key text PRIMARY KEY, value text NOT NULL)"));
        !locked.ok()) {
      return locked;
    }
    absl::StatusOr<PostgresResult> stored =
        db.Query("SELECT value::bigint FROM meta WHERE key = 'schema_version'");
    if (!stored.ok()) return stored.status();
    int64_t version = 0;
    if (stored->rows() > 0) {
      absl::StatusOr<int64_t> read = stored->Int(0, 0);
      if (!read.ok()) return read.status();
      version = *read;
    }
    if (version > PostgresMemoryStore::kSchemaVersion) {
      return absl::FailedPreconditionError(absl::StrCat(
          "database schema version ", version, " at ", db.display(),
          " is newer than this server's ", PostgresMemoryStore::kSchemaVersion,
          "; upgrade objmem-server"));
    }
    for (int64_t v = version; v < PostgresMemoryStore::kSchemaVersion; ++v) {
      if (absl::Status applied = db.Execute(kSchemaUpgrades[v]);
          !applied.ok()) {
        return applied;
      }
    }
    absl::StatusOr<PostgresResult> bumped = db.Query(
        "INSERT INTO meta VALUES ('schema_version', $1) "
        "ON CONFLICT (key) DO UPDATE SET value = excluded.value",
        PostgresParams().Int(PostgresMemoryStore::kSchemaVersion));
    return bumped.status();
  });
}

std::span<const uint8_t> Span(std::string_view bytes) { return AsBytes(bytes); }

absl::StatusOr<Instance> DecodeRow(const PostgresResult& row, int r,
                                   int first) {
  absl::StatusOr<int64_t> id = row.Int(r, first);
  if (!id.ok()) return id.status();
  absl::StatusOr<int64_t> created = row.Int(r, first + 3);
  if (!created.ok()) return created.status();
  absl::StatusOr<int64_t> event = row.Int(r, first + 4);
  if (!event.ok()) return event.status();
  return DecodeInstance({*id, row.Bytes(r, first + 1), row.Bytes(r, first + 2),
                         *created, *event, Span(row.Bytes(r, first + 5)),
                         Span(row.Bytes(r, first + 6))});
}

// Every integer of a one-integer-column result, in order.
absl::StatusOr<std::vector<int64_t>> Integers(const PostgresResult& result) {
  std::vector<int64_t> values;
  values.reserve(result.rows());
  for (int r = 0; r < result.rows(); ++r) {
    absl::StatusOr<int64_t> value = result.Int(r, 0);
    if (!value.ok()) return value.status();
    values.push_back(*value);
  }
  return values;
}

// The one integer of a one-row, one-column result.
absl::StatusOr<int64_t> OneInteger(const PostgresResult& result) {
  if (result.rows() != 1) {
    return absl::InternalError(
        absl::StrCat("expected one row, got ", result.rows()));
  }
  return result.Int(0, 0);
}

// A COPY field that must hold an integer.
absl::StatusOr<int64_t> CopyInt(const std::optional<std::string_view>& field) {
  if (!field) return absl::FailedPreconditionError("COPY field is NULL");
  return DecodePostgresInt(*field);
}

// The changes of a kLogQuery result.
absl::StatusOr<std::vector<LoggedChange>> DecodeLog(
    const PostgresResult& rows) {
  std::vector<LoggedChange> changes;
  changes.reserve(rows.rows());
  for (int r = 0; r < rows.rows(); ++r) {
    LoggedChange change;
    absl::StatusOr<int64_t> position = rows.Int(r, 0);
    if (!position.ok()) return position.status();
    absl::StatusOr<int64_t> kind_code = rows.Int(r, 1);
    if (!kind_code.ok()) return kind_code.status();
    absl::StatusOr<LoggedChange::Kind> kind = ChangeKindFromCode(*kind_code);
    if (!kind.ok()) return kind.status();
    change.version = *position;
    change.kind = *kind;
    absl::StatusOr<std::vector<InstanceId>> removed =
        FromBytes<InstanceId>(Span(rows.Bytes(r, 2)), "removed");
    if (!removed.ok()) return removed.status();
    change.removed = *std::move(removed);
    if (!rows.IsNull(r, 3)) {
      absl::StatusOr<Instance> instance = DecodeRow(rows, r, 3);
      if (!instance.ok()) return instance.status();
      change.inserted = *std::move(instance);
    }
    changes.push_back(std::move(change));
  }
  return changes;
}

}  // namespace

absl::StatusOr<std::unique_ptr<PostgresConnection>>
PostgresMemoryStore::ConnectTable(const PostgresAddress& address,
                                  std::chrono::milliseconds timeout,
                                  std::string_view table) {
  absl::StatusOr<std::unique_ptr<PostgresConnection>> db =
      PostgresConnection::Connect(address, timeout);
  if (!db.ok()) return db.status();
  absl::StatusOr<PostgresResult> found = (*db)->Query(
      "SELECT COUNT(*) FROM pg_tables WHERE schemaname = current_schema() "
      "AND tablename = $1",
      PostgresParams().Text(table));
  if (!found.ok()) return found.status();
  absl::StatusOr<int64_t> tables = found->Int(0, 0);
  if (!tables.ok()) return tables.status();
  if (*tables == 0) {
    return absl::FailedPreconditionError(
        absl::StrCat(address.display, " has no ", std::string(table),
                     " table yet: open its memory store first"));
  }
  return db;
}

absl::StatusOr<std::unique_ptr<PostgresMemoryStore>> PostgresMemoryStore::Open(
    const PostgresAddress& address, std::chrono::milliseconds timeout,
    std::string replica_id) {
  absl::StatusOr<std::unique_ptr<PostgresConnection>> writer =
      PostgresConnection::Connect(address, timeout);
  if (!writer.ok()) return writer.status();
  if (absl::Status upgraded = UpgradeSchema(**writer); !upgraded.ok()) {
    return upgraded;
  }
  absl::StatusOr<std::unique_ptr<PostgresConnection>> reader =
      PostgresConnection::Connect(address, timeout);
  if (!reader.ok()) return reader.status();
  return std::unique_ptr<PostgresMemoryStore>(
      new PostgresMemoryStore(address, timeout, std::move(replica_id),
                              *std::move(writer), *std::move(reader)));
}

absl::StatusOr<MemoryStore::BackupSummary> PostgresMemoryStore::Backup(
    const std::string&) const {
  return absl::UnimplementedError(absl::StrCat(
      "the memory is in PostgreSQL at ", address_.display,
      "; back it up with pg_dump or PostgreSQL's own replication"));
}

absl::StatusOr<std::optional<std::string>>
PostgresMemoryStore::Configuration() {
  absl::StatusOr<PostgresResult> stored =
      writer_->Query("SELECT value FROM meta WHERE key = 'configuration'");
  if (!stored.ok()) return stored.status();
  if (stored->rows() == 0) return std::optional<std::string>();
  return std::optional<std::string>(std::string(stored->Bytes(0, 0)));
}

absl::Status PostgresMemoryStore::SetConfiguration(
    const std::string& configuration) {
  return writer_
      ->Query(
          "INSERT INTO meta VALUES ('configuration', $1) "
          "ON CONFLICT (key) DO UPDATE SET value = excluded.value",
          PostgresParams().Text(configuration))
      .status();
}

absl::StatusOr<Inserted> PostgresMemoryStore::CommitInserts(
    std::span<const Insertion> insertions, std::optional<LogRead> then_read) {
  Inserted inserted;
  if (spare_ids_.size() < insertions.size()) {
    // Ids in blocks: one query for many commits. Unused ones leave gaps.
    absl::StatusOr<PostgresResult> drawn = writer_->Query(
        "SELECT nextval('instance_ids') FROM generate_series(1, $1::integer)",
        PostgresParams().Int(static_cast<int64_t>(std::max<size_t>(
            kIdBlock, insertions.size() - spare_ids_.size()))));
    if (!drawn.ok()) return drawn.status();
    absl::StatusOr<std::vector<int64_t>> ids = Integers(*drawn);
    if (!ids.ok()) return ids.status();
    spare_ids_.insert(spare_ids_.end(), ids->begin(), ids->end());
  }
  // Taken for good, even if the commit fails (it may have committed).
  inserted.ids.assign(spare_ids_.begin(),
                      spare_ids_.begin() + insertions.size());
  spare_ids_.erase(spare_ids_.begin(), spare_ids_.begin() + insertions.size());
  absl::Status committed = CommitWithIds(insertions, inserted.ids, std::nullopt,
                                         then_read, inserted);
  if (!committed.ok()) return committed;
  return inserted;
}

absl::Status PostgresMemoryStore::CommitWithIds(
    std::span<const Insertion> insertions, std::span<const InstanceId> ids,
    std::optional<PostgresStatement> then, std::optional<LogRead> then_read,
    Inserted& inserted) {
  // The rows, up to kRowsPerInsert to a statement (PostgreSQL takes at
  // most 65,535 parameters).
  std::vector<PostgresStatement> statements;
  for (size_t first = 0; first < insertions.size(); first += kRowsPerInsert) {
    const size_t end = std::min(insertions.size(), first + kRowsPerInsert);
    PostgresStatement insert, insert_clouds;
    insert.sql = absl::StrCat(
        "INSERT INTO instances(id, label, robot_id, created_unix_micros, "
        "event, shape, color, point_count)",
        Values(end - first, kInstanceTypes));
    insert_clouds.sql =
        absl::StrCat("INSERT INTO clouds(id, cloud_xyz, cloud_rgb)",
                     Values(end - first, kCloudTypes));
    for (size_t i = first; i < end; ++i) {
      const Instance& instance = *insertions[i].instance;
      const PointCloud& cloud = *insertions[i].cloud;
      insert.params.Int(ids[i])
          .Text(instance.label)
          .Text(instance.provenance.robot_id)
          .Int(instance.provenance.unix_micros)
          .Int(EventCode(instance.provenance.event))
          .Bytes(AsBytes(std::span<const float>(instance.view.shape)))
          .Bytes(AsBytes(std::span<const float>(instance.view.color)))
          .Int(static_cast<int64_t>(cloud.size()));
      insert_clouds.params.Int(ids[i])
          .Bytes(AsBytes(std::span<const float>(cloud.xyz)))
          .Bytes(std::span<const uint8_t>(cloud.rgb));
    }
    statements.push_back(std::move(insert));
    statements.push_back(std::move(insert_clouds));
  }
  // A track's views (a few, by one Correct) say where they were seen: their
  // rows' NULL columns set in the same transaction.
  for (size_t i = 0; i < insertions.size(); ++i) {
    const std::optional<TrackOrigin>& track =
        insertions[i].instance->provenance.track;
    if (!track) continue;
    PostgresStatement origin;
    origin.sql =
        "UPDATE instances SET track_robot_id = $2, track_session = $3, "
        "track_id = $4::bigint, track_stamp = $5::double precision "
        "WHERE id = $1::bigint";
    origin.params.Int(ids[i])
        .Text(track->robot_id)
        .Text(track->session)
        .Int(track->track_id)
        .Double(track->stamp);
    statements.push_back(std::move(origin));
  }
  // Last but `then`: the positions, held until COMMIT (see the class
  // comment), and the notification the commit sends.
  PostgresStatement log;
  log.sql =
      "WITH head AS (UPDATE log_head SET position = position + $1::bigint "
      "RETURNING position), logged AS ("
      "INSERT INTO changes(position, kind, instance_id, removed, origin) "
      "SELECT head.position - $1::bigint + u.n, 0, u.id, ''::bytea, $4 "
      "FROM head, unnest($2::bigint[]) WITH ORDINALITY AS u(id, n) "
      "RETURNING position) "
      "SELECT position FROM logged, (SELECT pg_notify($3, $4)) notified";
  log.params.Int(static_cast<int64_t>(ids.size()))
      .Text(absl::StrCat("{", absl::StrJoin(ids, ","), "}"))
      .Text(kChannel)
      .Text(replica_id_);
  statements.push_back(std::move(log));
  const size_t logged_at = statements.size() - 1;
  absl::StatusOr<std::vector<AuditRecord>> audits =
      InsertionAudits(insertions, ids, replica_id_);
  if (!audits.ok()) return audits.status();
  if (!audits->empty()) statements.push_back(AuditStatement(*audits));
  for (size_t i = 0; i < insertions.size(); ++i) {
    if (insertions[i].answers != nullptr) {
      statements.push_back(
          AnswerReviewStatement(*insertions[i].answers, ids[i]));
    }
  }
  if (then) statements.push_back(*std::move(then));
  std::vector<PostgresStatement> after_commit;
  if (then_read) after_commit.push_back(LogStatement(*then_read));
  absl::StatusOr<std::vector<PostgresResult>> results =
      writer_->Transaction(statements, after_commit);
  if (!results.ok()) return results.status();
  absl::StatusOr<std::vector<int64_t>> positions =
      Integers((*results)[logged_at]);
  if (!positions.ok()) return positions.status();
  if (positions->size() != ids.size()) {
    return absl::InternalError(absl::StrCat("logged ", positions->size(),
                                            " positions for ", ids.size(),
                                            " instances"));
  }
  // No instances (an import of an empty batch) take no position.
  inserted.last = positions->empty()
                      ? 0
                      : *std::max_element(positions->begin(), positions->end());
  if (then_read && results->size() > statements.size()) {
    absl::StatusOr<std::vector<LoggedChange>> log = DecodeLog(results->back());
    if (log.ok()) inserted.log = *std::move(log);
  }
  return absl::OkStatus();
}

absl::Status PostgresMemoryStore::Import(std::span<const Insertion> insertions,
                                         InstanceId next_id) {
  std::vector<InstanceId> ids;
  for (const Insertion& insertion : insertions) {
    ids.push_back(insertion.instance->id);
  }
  // New ids continue past every id the old memory ever gave.
  PostgresStatement sequence;
  sequence.sql = "SELECT setval('instance_ids', $1::bigint, false)";
  sequence.params.Int(next_id);
  Inserted inserted;
  return CommitWithIds(insertions, ids, std::move(sequence), std::nullopt,
                       inserted);
}

absl::StatusOr<Removal> PostgresMemoryStore::CommitRemoval(
    LoggedChange::Kind kind, std::string_view delete_sql, PostgresParams params,
    std::string missing, const Requester& requester) {
  Removal removal;
  absl::Status committed =
      InPostgresTransaction(*writer_, [&]() -> absl::Status {
        absl::StatusOr<PostgresResult> removed =
            writer_->Query(delete_sql, std::move(params));
        if (!removed.ok()) return removed.status();
        absl::StatusOr<std::vector<int64_t>> ids = Integers(*removed);
        if (!ids.ok()) return ids.status();
        removal.removed = *std::move(ids);
        if (removal.removed.empty()) return absl::NotFoundError(missing);
        std::string label(removed->Bytes(0, 1));
        std::sort(removal.removed.begin(), removal.removed.end());
        absl::StatusOr<PostgresResult> logged = writer_->Query(
            "WITH head AS (UPDATE log_head SET position = position + 1 "
            "RETURNING position), logged AS ("
            "INSERT INTO changes(position, kind, instance_id, removed, origin) "
            "SELECT head.position, $1::smallint, 0, $2::bytea, $4 FROM head "
            "RETURNING position) "
            "SELECT position FROM logged, (SELECT pg_notify($3, $4)) notified",
            PostgresParams()
                .Int(static_cast<int64_t>(kind))
                .Bytes(AsBytes(std::span<const InstanceId>(removal.removed)))
                .Text(kChannel)
                .Text(replica_id_));
        if (!logged.ok()) return logged.status();
        absl::StatusOr<int64_t> position = OneInteger(*logged);
        if (!position.ok()) return position.status();
        removal.version = *position;
        const AuditRecord audit = RemovalAudit(kind, removal, std::move(label),
                                               requester, replica_id_);
        PostgresStatement audited = AuditStatement({&audit, 1});
        return writer_->Query(audited.sql, std::move(audited.params)).status();
      });
  if (!committed.ok()) return committed;
  return removal;
}

absl::StatusOr<Removal> PostgresMemoryStore::CommitDelete(
    InstanceId id, const Requester& requester) {
  return CommitRemoval(
      LoggedChange::Kind::kDelete,
      "DELETE FROM instances WHERE id = $1 RETURNING id, label",
      PostgresParams().Int(id),
      absl::StrCat("instance ", id, " does not exist"), requester);
}

absl::StatusOr<Removal> PostgresMemoryStore::CommitForget(
    const std::string& label, const Requester& requester) {
  return CommitRemoval(
      LoggedChange::Kind::kForget,
      "DELETE FROM instances WHERE label = $1 RETURNING id, label",
      PostgresParams().Text(label),
      absl::StrCat("category '", label, "' has no instance"), requester);
}

absl::StatusOr<MemoryVersion> PostgresMemoryStore::LoadInstances(
    const std::function<absl::Status(Instance)>& visit) {
  MemoryVersion version = 0;
  absl::Status loaded = InPostgresTransaction(
      *writer_,
      [&]() -> absl::Status {
        absl::StatusOr<PostgresResult> head =
            writer_->Query("SELECT position FROM log_head");
        if (!head.ok()) return head.status();
        absl::StatusOr<int64_t> position = OneInteger(*head);
        if (!position.ok()) return position.status();
        version = *position;
        return writer_->CopyOut(
            "COPY (SELECT id, label, robot_id, created_unix_micros, event, "
            "shape, color FROM instances ORDER BY id) TO STDOUT "
            "(FORMAT binary)",
            [&](const PostgresCopyReader::Row& row) -> absl::Status {
              if (row.size() != 7) {
                return absl::InternalError("COPY row of instances is not 7");
              }
              absl::StatusOr<int64_t> id = CopyInt(row[0]);
              if (!id.ok()) return id.status();
              absl::StatusOr<int64_t> created = CopyInt(row[3]);
              if (!created.ok()) return created.status();
              absl::StatusOr<int64_t> event = CopyInt(row[4]);
              if (!event.ok()) return event.status();
              absl::StatusOr<Instance> instance =
                  DecodeInstance({*id, row[1].value_or(""), row[2].value_or(""),
                                  *created, *event, Span(row[5].value_or("")),
                                  Span(row[6].value_or(""))});
              if (!instance.ok()) return instance.status();
              return visit(*std::move(instance));
            });
      },
      "BEGIN ISOLATION LEVEL REPEATABLE READ READ ONLY");
  if (!loaded.ok()) return loaded;
  return version;
}

absl::Status PostgresMemoryStore::LoadClouds(
    const std::function<absl::Status(InstanceId, PointCloud)>& visit) {
  return writer_->CopyOut(
      "COPY (SELECT id, cloud_xyz, cloud_rgb FROM clouds ORDER BY id) TO "
      "STDOUT (FORMAT binary)",
      [&](const PostgresCopyReader::Row& row) -> absl::Status {
        if (row.size() != 3) {
          return absl::InternalError("COPY row of clouds is not 3");
        }
        absl::StatusOr<int64_t> id = CopyInt(row[0]);
        if (!id.ok()) return id.status();
        absl::StatusOr<PointCloud> cloud =
            DecodeCloud(Span(row[1].value_or("")), Span(row[2].value_or("")));
        if (!cloud.ok()) return cloud.status();
        return visit(*id, *std::move(cloud));
      });
}

absl::Status PostgresMemoryStore::UpdateViews(
    std::span<const std::pair<InstanceId, ObjectView>> views,
    const std::string& configuration, const Requester& requester) {
  return InPostgresTransaction(*writer_, [&]() -> absl::Status {
    for (const auto& [id, view] : views) {
      absl::StatusOr<PostgresResult> updated = writer_->Query(
          "UPDATE instances SET shape = $2, color = $3 WHERE id = $1",
          PostgresParams()
              .Int(id)
              .Bytes(AsBytes(std::span<const float>(view.shape)))
              .Bytes(AsBytes(std::span<const float>(view.color))));
      if (!updated.ok()) return updated.status();
    }
    if (absl::Status saved = SetConfiguration(configuration); !saved.ok()) {
      return saved;
    }
    const AuditRecord audit =
        RedescribeAudit(views.size(), requester, replica_id_);
    PostgresStatement audited = AuditStatement({&audit, 1});
    return writer_->Query(audited.sql, std::move(audited.params)).status();
  });
}

PostgresStatement PostgresMemoryStore::LogStatement(const LogRead& read) const {
  PostgresStatement statement;
  statement.sql = std::string(kLogQuery);
  statement.params.Int(read.after)
      .Int(read.limit)
      .Text(read.with_own_instances ? std::string() : replica_id_);
  return statement;
}

absl::StatusOr<std::vector<LoggedChange>> PostgresMemoryStore::ReadLog(
    const LogRead& read) {
  const PostgresStatement statement = LogStatement(read);
  absl::StatusOr<PostgresResult> rows =
      writer_->Query(statement.sql, statement.params);
  if (!rows.ok()) return rows.status();
  return DecodeLog(*rows);
}

absl::StatusOr<bool> PostgresMemoryStore::WaitForChange(
    std::chrono::milliseconds timeout) {
  if (listener_ == nullptr) {
    absl::StatusOr<std::unique_ptr<PostgresConnection>> connection =
        PostgresConnection::Connect(address_, timeout_);
    if (!connection.ok()) return connection.status();
    listener_ = *std::move(connection);
  }
  if (!listening_) {
    if (absl::Status listen =
            listener_->Execute(absl::StrCat("LISTEN ", kChannel));
        !listen.ok()) {
      return listen;
    }
    listening_ = true;
    last_heard_ = std::chrono::steady_clock::now();
    return true;  // changes may have come while nobody listened
  }
  absl::StatusOr<bool> notified =
      listener_->WaitForNotification(timeout, replica_id_);
  if (!notified.ok()) {
    listening_ = false;  // LISTEN again once reconnected
    return notified;
  }
  const auto now = std::chrono::steady_clock::now();
  if (*notified) {
    last_heard_ = now;
  } else if (now - last_heard_ >= timeout_) {
    // A quiet channel looks like a half-open connection: ask.
    if (absl::Status alive = listener_->Execute("SELECT 1"); !alive.ok()) {
      listening_ = false;
      return alive;
    }
    last_heard_ = now;
  }
  return notified;
}

absl::Status PostgresMemoryStore::RegisterReplica(const std::string& address) {
  std::lock_guard lock(reader_mutex_);
  return reader_
      ->Query(
          "INSERT INTO replicas(replica_id, address) VALUES ($1, $2) "
          "ON CONFLICT (replica_id) DO UPDATE SET address = excluded.address",
          PostgresParams().Text(replica_id_).Text(address))
      .status();
}

absl::StatusOr<std::string> PostgresMemoryStore::ReplicaAddress(
    const std::string& replica_id) {
  std::lock_guard lock(reader_mutex_);
  absl::StatusOr<PostgresResult> rows =
      reader_->Query("SELECT address FROM replicas WHERE replica_id = $1",
                     PostgresParams().Text(replica_id));
  if (!rows.ok()) return rows.status();
  if (rows->rows() == 0) {
    return absl::NotFoundError(
        absl::StrCat("replica '", replica_id.substr(0, 64), "' is unknown"));
  }
  return std::string(rows->Bytes(0, 0));
}

absl::StatusOr<std::vector<InstanceRecord>> PostgresMemoryStore::List(
    const InstanceFilter& filter, InstanceId after_id, int limit) {
  std::lock_guard lock(reader_mutex_);
  absl::StatusOr<PostgresResult> rows = reader_->Query(
      "SELECT id, label, robot_id, created_unix_micros, event, point_count, "
      "track_robot_id, track_session, track_id, track_stamp "
      "FROM instances WHERE id > $1 AND ($2 = '' OR label = $2) "
      "AND ($3 = '' OR robot_id = $3) AND ($5 = 0 OR id = $5) "
      "ORDER BY id LIMIT $4",
      PostgresParams()
          .Int(after_id)
          .Text(filter.category)
          .Text(filter.robot_id)
          .Int(limit)
          .Int(filter.id));
  if (!rows.ok()) return rows.status();
  std::vector<InstanceRecord> records;
  for (int r = 0; r < rows->rows(); ++r) {
    absl::StatusOr<int64_t> id = rows->Int(r, 0);
    if (!id.ok()) return id.status();
    absl::StatusOr<int64_t> created = rows->Int(r, 3);
    if (!created.ok()) return created.status();
    absl::StatusOr<int64_t> event_code = rows->Int(r, 4);
    if (!event_code.ok()) return event_code.status();
    absl::StatusOr<LearningEvent> event = EventFromCode(*event_code);
    if (!event.ok()) return event.status();
    absl::StatusOr<int64_t> points = rows->Int(r, 5);
    if (!points.ok()) return points.status();
    InstanceRecord record;
    record.id = *id;
    record.label = std::string(rows->Bytes(r, 1));
    record.provenance.robot_id = std::string(rows->Bytes(r, 2));
    record.provenance.unix_micros = *created;
    record.provenance.event = *event;
    record.point_count = *points;
    if (!rows->IsNull(r, 6)) {
      absl::StatusOr<int64_t> track_id = rows->Int(r, 8);
      if (!track_id.ok()) return track_id.status();
      absl::StatusOr<double> stamp = rows->Double(r, 9);
      if (!stamp.ok()) return stamp.status();
      record.provenance.track =
          TrackOrigin{std::string(rows->Bytes(r, 6)),
                      std::string(rows->Bytes(r, 7)), *track_id, *stamp};
    }
    records.push_back(std::move(record));
  }
  return records;
}

absl::StatusOr<PointCloud> PostgresMemoryStore::Cloud(InstanceId id) {
  std::lock_guard lock(reader_mutex_);
  absl::StatusOr<PostgresResult> rows =
      reader_->Query("SELECT cloud_xyz, cloud_rgb FROM clouds WHERE id = $1",
                     PostgresParams().Int(id));
  if (!rows.ok()) return rows.status();
  if (rows->rows() == 0) {
    return absl::NotFoundError(
        absl::StrCat("instance ", id, " does not exist"));
  }
  return DecodeCloud(Span(rows->Bytes(0, 0)), Span(rows->Bytes(0, 1)));
}

absl::StatusOr<int64_t> PostgresMemoryStore::InstanceCount() {
  absl::StatusOr<PostgresResult> rows =
      writer_->Query("SELECT COUNT(*) FROM instances");
  if (!rows.ok()) return rows.status();
  return OneInteger(*rows);
}

absl::StatusOr<bool> PostgresMemoryStore::IsEmpty() {
  absl::StatusOr<PostgresResult> rows = writer_->Query(
      "SELECT (SELECT COUNT(*) FROM instances) + (SELECT COUNT(*) FROM tokens)"
      " + (SELECT COUNT(*) FROM meta WHERE key = 'configuration')");
  if (!rows.ok()) return rows.status();
  absl::StatusOr<int64_t> count = OneInteger(*rows);
  if (!count.ok()) return count.status();
  return *count == 0;
}

}  // namespace objmem::storage
