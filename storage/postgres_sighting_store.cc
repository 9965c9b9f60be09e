#include "storage/postgres_sighting_store.h"

#include "absl/strings/str_cat.h"
#include "storage/instance_codec.h"
#include "storage/postgres_memory_store.h"

namespace objmem::storage {

absl::StatusOr<std::unique_ptr<PostgresSightingStore>>
PostgresSightingStore::Open(const PostgresAddress& address,
                            std::chrono::milliseconds timeout) {
  absl::StatusOr<std::unique_ptr<PostgresConnection>> db =
      PostgresMemoryStore::ConnectTable(address, timeout, "sightings");
  if (!db.ok()) return db.status();
  return std::unique_ptr<PostgresSightingStore>(
      new PostgresSightingStore(*std::move(db)));
}

absl::Status PostgresSightingStore::Upsert(
    std::span<const Sighting> sightings) {
  std::vector<PostgresStatement> statements;
  statements.reserve(sightings.size());
  for (const Sighting& sighting : sightings) {
    statements.push_back(
        {"INSERT INTO sightings(robot_id, session, "
         "session_opened_unix_micros, track_id, label, frame, "
         "first_seen_unix_micros, last_seen_unix_micros, state) "
         "VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9) "
         "ON CONFLICT (robot_id, session, session_opened_unix_micros, "
         "track_id) DO UPDATE SET label = excluded.label, "
         "frame = excluded.frame, "
         "last_seen_unix_micros = excluded.last_seen_unix_micros, "
         "state = excluded.state",
         PostgresParams()
             .Text(sighting.robot_id)
             .Text(sighting.session)
             .Int(sighting.session_opened_unix_micros)
             .Int(sighting.track_id)
             .Text(sighting.label)
             .Text(sighting.frame)
             .Int(sighting.first_seen_unix_micros)
             .Int(sighting.last_seen_unix_micros)
             .Bytes(EncodeState(sighting))});
  }
  return db_->Transaction(statements).status();
}

absl::StatusOr<std::vector<Sighting>> PostgresSightingStore::Select(
    const SightingQuery& query) {
  // Only the conditions asked for, so that the label's index serves.
  std::string sql =
      "SELECT robot_id, session, session_opened_unix_micros, track_id, label, "
      "frame, first_seen_unix_micros, last_seen_unix_micros, state "
      "FROM sightings WHERE last_seen_unix_micros >= $1";
  PostgresParams params;
  params.Int(query.since_unix_micros);
  int next = 2;
  auto equal = [&](const char* column, const std::string& value) {
    if (value.empty()) return;
    absl::StrAppend(&sql, " AND ", column, " = $", next++);
    params.Text(value);
  };
  equal("label", query.label);
  equal("robot_id", query.robot_id);
  equal("frame", query.frame);
  if (query.until_unix_micros != 0) {
    absl::StrAppend(&sql, " AND last_seen_unix_micros < $", next++);
    params.Int(query.until_unix_micros);
  }
  absl::StrAppend(&sql, " ORDER BY last_seen_unix_micros DESC LIMIT $", next);
  params.Int(query.limit);
  absl::StatusOr<PostgresResult> rows = db_->Query(sql, std::move(params));
  if (!rows.ok()) return rows.status();
  std::vector<Sighting> sightings;
  sightings.reserve(rows->rows());
  for (int r = 0; r < rows->rows(); ++r) {
    Sighting& sighting = sightings.emplace_back();
    sighting.robot_id = std::string(rows->Bytes(r, 0));
    sighting.session = std::string(rows->Bytes(r, 1));
    sighting.label = std::string(rows->Bytes(r, 4));
    sighting.frame = std::string(rows->Bytes(r, 5));
    for (auto [column, to] :
         {std::pair{2, &sighting.session_opened_unix_micros},
          {3, &sighting.track_id},
          {6, &sighting.first_seen_unix_micros},
          {7, &sighting.last_seen_unix_micros}}) {
      absl::StatusOr<int64_t> value = rows->Int(r, column);
      if (!value.ok()) return value.status();
      *to = *value;
    }
    if (absl::Status decoded =
            DecodeState(AsBytes(rows->Bytes(r, 8)), sighting);
        !decoded.ok()) {
      return decoded;
    }
  }
  return sightings;
}

absl::StatusOr<int64_t> PostgresSightingStore::DeleteBefore(
    int64_t cutoff_unix_micros, int limit) {
  absl::StatusOr<PostgresResult> removed = db_->Query(
      "DELETE FROM sightings WHERE (robot_id, session, "
      "session_opened_unix_micros, track_id) IN (SELECT robot_id, session, "
      "session_opened_unix_micros, track_id FROM sightings "
      "WHERE last_seen_unix_micros < $1 ORDER BY last_seen_unix_micros "
      "LIMIT $2)",
      PostgresParams().Int(cutoff_unix_micros).Int(limit));
  if (!removed.ok()) return removed.status();
  return removed->affected();
}

}  // namespace objmem::storage
