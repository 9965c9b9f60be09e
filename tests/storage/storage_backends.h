#ifndef OBJMEM_TESTS_STORAGE_STORAGE_BACKENDS_H_
#define OBJMEM_TESTS_STORAGE_STORAGE_BACKENDS_H_

// Runs a storage test against both backends: SQLite in a temporary folder
// and a real PostgreSQL (one server per test suite, a fresh database per
// test).
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "storage/sqlite_database.h"
#include "storage/sqlite_memory_store.h"
#include "storage/storage.h"
#include "tests/postgres_server.h"

namespace objmem::storage {

class StorageBackendTest : public ::testing::TestWithParam<std::string> {
 protected:
  static void TearDownTestSuite() { postgres_.reset(); }

  void SetUp() override {
    if (GetParam() == "postgresql") {
      if (postgres_ == nullptr) {
        OBJMEM_START_POSTGRES(started);
        postgres_ = std::move(started);
      }
      location_.database = postgres_->Uri("test" + std::to_string(++count_));
    } else {
      location_.data_dir = dir_.path() + "/data";
    }
  }

  // Opens the test's storage (again, for a reopen).
  Storage Open() {
    absl::StatusOr<Storage> storage = OpenStorage(location_);
    EXPECT_TRUE(storage.ok()) << storage.status();
    return storage.ok() ? *std::move(storage) : Storage{};
  }

  // Runs `sqlite` on the test's SQLite main file, or `postgres` on its
  // PostgreSQL database, with the storage closed: a store made as an older
  // server left it.
  void ExecuteOnClosedStore(const std::string& sqlite,
                            const std::string& postgres) {
    if (GetParam() == "sqlite") {
      absl::StatusOr<std::unique_ptr<SqliteDatabase>> db = SqliteDatabase::Open(
          location_.data_dir + "/" + SqliteMemoryStore::kFileName,
          /*create=*/false);
      ASSERT_TRUE(db.ok()) << db.status();
      const absl::Status done = (*db)->Execute(sqlite);
      ASSERT_TRUE(done.ok()) << done;
    } else {
      postgres_->Psql("test" + std::to_string(count_), postgres);
    }
  }

  objmem::testing::TempDir dir_;
  StorageLocation location_;
  inline static std::unique_ptr<objmem::testing::PostgresServer> postgres_;
  inline static int count_ = 0;
};

inline std::string BackendName(
    const ::testing::TestParamInfo<std::string>& info) {
  return info.param;
}

}  // namespace objmem::storage

#define OBJMEM_STORAGE_BACKENDS(suite)                                \
  INSTANTIATE_TEST_SUITE_P(Backends, suite,                           \
                           ::testing::Values("sqlite", "postgresql"), \
                           ::objmem::storage::BackendName)

#endif  // OBJMEM_TESTS_STORAGE_STORAGE_BACKENDS_H_
