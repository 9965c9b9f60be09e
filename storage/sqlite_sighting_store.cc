#include "storage/sqlite_sighting_store.h"

#include "absl/strings/str_cat.h"
#include "storage/instance_codec.h"
#include "storage/sqlite_memory_store.h"

namespace objmem::storage {

absl::StatusOr<std::unique_ptr<SqliteSightingStore>> SqliteSightingStore::Open(
    const std::string& data_dir) {
  absl::StatusOr<std::unique_ptr<SqliteDatabase>> db =
      SqliteMemoryStore::OpenTable(data_dir, "sightings");
  if (!db.ok()) return db.status();
  return std::unique_ptr<SqliteSightingStore>(
      new SqliteSightingStore(*std::move(db)));
}

absl::Status SqliteSightingStore::Upsert(std::span<const Sighting> sightings) {
  absl::StatusOr<SqliteTransaction> transaction =
      SqliteTransaction::Begin(*db_);
  if (!transaction.ok()) return transaction.status();
  absl::StatusOr<SqliteStatement> upsert = SqliteStatement::Prepare(
      *db_,
      "INSERT INTO sightings(robot_id, session, session_opened_unix_micros, "
      "track_id, label, frame, first_seen_unix_micros, last_seen_unix_micros, "
      "state) VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9) "
      "ON CONFLICT(robot_id, session, session_opened_unix_micros, track_id) "
      "DO UPDATE SET label = excluded.label, frame = excluded.frame, "
      "last_seen_unix_micros = excluded.last_seen_unix_micros, "
      "state = excluded.state");
  if (!upsert.ok()) return upsert.status();
  for (const Sighting& sighting : sightings) {
    const std::vector<uint8_t> state = EncodeState(sighting);
    upsert->BindText(1, sighting.robot_id);
    upsert->BindText(2, sighting.session);
    upsert->BindInt(3, sighting.session_opened_unix_micros);
    upsert->BindInt(4, sighting.track_id);
    upsert->BindText(5, sighting.label);
    upsert->BindText(6, sighting.frame);
    upsert->BindInt(7, sighting.first_seen_unix_micros);
    upsert->BindInt(8, sighting.last_seen_unix_micros);
    upsert->BindBlob(9, state);
    if (absl::Status run = upsert->Run(); !run.ok()) return run;
  }
  return transaction->Commit();
}

absl::StatusOr<std::vector<Sighting>> SqliteSightingStore::Select(
    const SightingQuery& query) {
  // Only the conditions asked for, so that the label's index serves.
  std::string sql =
      "SELECT robot_id, session, session_opened_unix_micros, track_id, label, "
      "frame, first_seen_unix_micros, last_seen_unix_micros, state "
      "FROM sightings WHERE last_seen_unix_micros >= ?1";
  if (!query.label.empty()) absl::StrAppend(&sql, " AND label = ?2");
  if (!query.robot_id.empty()) absl::StrAppend(&sql, " AND robot_id = ?3");
  if (!query.frame.empty()) absl::StrAppend(&sql, " AND frame = ?4");
  if (query.until_unix_micros != 0) {
    absl::StrAppend(&sql, " AND last_seen_unix_micros < ?5");
  }
  absl::StrAppend(&sql, " ORDER BY last_seen_unix_micros DESC LIMIT ?6");
  absl::StatusOr<SqliteStatement> select = SqliteStatement::Prepare(*db_, sql);
  if (!select.ok()) return select.status();
  select->BindInt(1, query.since_unix_micros);
  if (!query.label.empty()) select->BindText(2, query.label);
  if (!query.robot_id.empty()) select->BindText(3, query.robot_id);
  if (!query.frame.empty()) select->BindText(4, query.frame);
  if (query.until_unix_micros != 0) select->BindInt(5, query.until_unix_micros);
  select->BindInt(6, query.limit);
  std::vector<Sighting> sightings;
  while (true) {
    absl::StatusOr<bool> row = select->Step();
    if (!row.ok()) return row.status();
    if (!*row) return sightings;
    Sighting& sighting = sightings.emplace_back();
    sighting.robot_id = select->ColumnText(0);
    sighting.session = select->ColumnText(1);
    sighting.session_opened_unix_micros = select->ColumnInt(2);
    sighting.track_id = select->ColumnInt(3);
    sighting.label = select->ColumnText(4);
    sighting.frame = select->ColumnText(5);
    sighting.first_seen_unix_micros = select->ColumnInt(6);
    sighting.last_seen_unix_micros = select->ColumnInt(7);
    if (absl::Status decoded = DecodeState(select->ColumnBlob(8), sighting);
        !decoded.ok()) {
      return decoded;
    }
  }
}

absl::StatusOr<int64_t> SqliteSightingStore::DeleteBefore(
    int64_t cutoff_unix_micros, int limit) {
  absl::StatusOr<SqliteStatement> remove = SqliteStatement::Prepare(
      *db_,
      "DELETE FROM sightings WHERE rowid IN (SELECT rowid FROM sightings "
      "WHERE last_seen_unix_micros < ?1 ORDER BY last_seen_unix_micros "
      "LIMIT ?2)");
  if (!remove.ok()) return remove.status();
  remove->BindInt(1, cutoff_unix_micros);
  remove->BindInt(2, limit);
  if (absl::Status run = remove->Run(); !run.ok()) return run;
  return db_->Changes();
}

}  // namespace objmem::storage
