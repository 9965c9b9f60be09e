#include "storage/migration.h"

#include <filesystem>
#include <vector>

#include "absl/strings/str_cat.h"
#include "storage/postgres_memory_store.h"
#include "storage/postgres_token_store.h"
#include "storage/sqlite_memory_store.h"
#include "storage/sqlite_token_store.h"

namespace objmem::storage {
namespace {

// Instances per transaction: bounds the RAM the copy holds at once.
constexpr size_t kBatch = 500;

}  // namespace

absl::StatusOr<MigrationSummary> MigrateSqliteToPostgres(
    const std::string& data_dir, const std::string& database,
    std::chrono::milliseconds connect_timeout) {
  const std::string file =
      (std::filesystem::path(data_dir) / SqliteMemoryStore::kFileName).string();
  std::error_code error;
  if (!std::filesystem::is_regular_file(file, error)) {
    return absl::NotFoundError(absl::StrCat("from_data_dir ", data_dir,
                                            " holds no ",
                                            SqliteMemoryStore::kFileName));
  }
  absl::StatusOr<std::unique_ptr<SqliteMemoryStore>> source =
      SqliteMemoryStore::Open(data_dir);
  if (!source.ok()) return source.status();
  absl::StatusOr<std::unique_ptr<SqliteTokenStore>> source_tokens =
      SqliteTokenStore::Open(data_dir);
  if (!source_tokens.ok()) return source_tokens.status();
  absl::StatusOr<PostgresAddress> address = ParsePostgresUri(database);
  if (!address.ok()) return address.status();
  absl::StatusOr<std::unique_ptr<PostgresMemoryStore>> target =
      PostgresMemoryStore::Open(*address, connect_timeout);
  if (!target.ok()) return target.status();
  absl::StatusOr<std::unique_ptr<PostgresTokenStore>> target_tokens =
      PostgresTokenStore::Open(*address, connect_timeout);
  if (!target_tokens.ok()) return target_tokens.status();

  absl::StatusOr<bool> empty = (*target)->IsEmpty();
  if (!empty.ok()) return empty.status();
  if (!*empty) {
    return absl::FailedPreconditionError(absl::StrCat(
        address->display,
        " already holds a memory (instances, a configuration or tokens); "
        "migrate into an empty database"));
  }
  MigrationSummary summary;
  summary.source = file;
  summary.target = address->display;
  absl::StatusOr<std::optional<std::string>> configuration =
      (*source)->Configuration();
  if (!configuration.ok()) return configuration.status();
  summary.configuration = *configuration;
  if (*configuration) {
    if (absl::Status set = (*target)->SetConfiguration(**configuration);
        !set.ok()) {
      return set;
    }
  }

  // The ids continue past the old memory's, even past deleted instances.
  // Import batches as they come; the sequence is set with the last one.
  std::vector<std::pair<Instance, PointCloud>> batch;
  const auto flush = [&](InstanceId next_id) -> absl::Status {
    if (batch.empty() && next_id == 0) return absl::OkStatus();
    std::vector<Insertion> insertions;
    for (auto& [instance, cloud] : batch) {
      insertions.push_back({&instance, &cloud});
    }
    absl::Status imported = (*target)->Import(insertions, next_id);
    summary.instances += static_cast<int64_t>(batch.size());
    batch.clear();
    return imported;
  };
  InstanceId largest = 0;
  absl::StatusOr<InstanceId> next_id =
      (*source)->Export([&](Instance instance, PointCloud cloud) {
        largest = instance.id;
        batch.emplace_back(std::move(instance), std::move(cloud));
        return batch.size() == kBatch ? flush(largest + 1) : absl::OkStatus();
      });
  if (!next_id.ok()) return next_id.status();
  if (absl::Status last = flush(*next_id); !last.ok()) return last;

  absl::StatusOr<std::vector<TokenStore::StoredToken>> tokens =
      (*source_tokens)->Export();
  if (!tokens.ok()) return tokens.status();
  for (const TokenStore::StoredToken& token : *tokens) {
    if (absl::Status imported = (*target_tokens)->Import(token);
        !imported.ok()) {
      return imported;
    }
  }
  summary.tokens = static_cast<int64_t>(tokens->size());

  // Verify: what PostgreSQL holds now is what SQLite held.
  absl::StatusOr<int64_t> stored = (*target)->InstanceCount();
  if (!stored.ok()) return stored.status();
  absl::StatusOr<std::vector<TokenStore::StoredToken>> stored_tokens =
      (*target_tokens)->Export();
  if (!stored_tokens.ok()) return stored_tokens.status();
  if (*stored != summary.instances ||
      static_cast<int64_t>(stored_tokens->size()) != summary.tokens) {
    return absl::FailedPreconditionError(absl::StrCat(
        "after the copy ", address->display, " holds ", *stored,
        " instances and ", stored_tokens->size(), " tokens, but ", file,
        " holds ", summary.instances, " and ", summary.tokens));
  }
  return summary;
}

}  // namespace objmem::storage
