#ifndef OBJMEM_STORAGE_MIGRATION_H_
#define OBJMEM_STORAGE_MIGRATION_H_

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "absl/status/statusor.h"

namespace objmem::storage {

struct MigrationSummary {
  int64_t instances = 0;
  int64_t tokens = 0;
  std::optional<std::string> configuration;
  std::string source;  // the SQLite file
  std::string target;  // the database, without its password
};

// Copies the SQLite memory in `data_dir` (instances with their ids, raw
// clouds and provenance, the configuration, the tokens) into the empty
// PostgreSQL database `database`, then checks the counts. NotFound when
// there is no objmem.db in data_dir; FailedPrecondition when the target
// already holds a memory (nothing is written then) or the counts differ.
absl::StatusOr<MigrationSummary> MigrateSqliteToPostgres(
    const std::string& data_dir, const std::string& database,
    std::chrono::milliseconds connect_timeout);

}  // namespace objmem::storage

#endif  // OBJMEM_STORAGE_MIGRATION_H_
