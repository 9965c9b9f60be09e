// MemoryStore on both backends, real SQLite files and a real PostgreSQL:
// what is committed comes back whole after a reopen, listings filter and
// page, ids are never reused, and the change log holds every change in
// order, never skipping one even when several writers commit at once.
#include "storage/memory_store.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <map>
#include <thread>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "storage/instance_codec.h"
#include "storage/postgres_memory_store.h"
#include "storage/sqlite_database.h"
#include "storage/sqlite_memory_store.h"
#include "tests/storage/storage_backends.h"
#include "tests/test_data.h"

namespace objmem::storage {
namespace {

using testing::TempDir;

struct Taught {
  Instance instance;
  PointCloud cloud;
};

Taught MakeInstance(int seed, const std::string& label,
                    const std::string& robot, int points) {
  Taught t;
  t.instance.label = label;
  t.instance.view.shape = {0.25f * seed, 0.5f, 0.125f};
  t.instance.view.color = {0.1f, 0.2f, 0.3f * seed};
  t.instance.provenance = {robot, 1'000'000 + seed, LearningEvent::kTeach};
  for (int i = 0; i < points; ++i) {
    t.cloud.xyz.insert(t.cloud.xyz.end(), {0.01f * i, 0.02f, -0.03f * seed});
    t.cloud.rgb.insert(t.cloud.rgb.end(), {10, 20, static_cast<uint8_t>(i)});
  }
  return t;
}

absl::StatusOr<MemoryVersion> Insert(MemoryStore& store,
                                     std::vector<Taught>& taught) {
  std::vector<Insertion> insertions;
  for (Taught& t : taught) insertions.push_back({&t.instance, &t.cloud});
  absl::StatusOr<Inserted> inserted = store.CommitInserts(insertions);
  if (!inserted.ok()) return inserted.status();
  EXPECT_EQ(inserted->ids.size(), taught.size());
  for (size_t i = 0; i < taught.size(); ++i) {
    taught[i].instance.id = inserted->ids[i];
  }
  return inserted->last;
}

// Every instance a load visits (in no particular order, each on the
// calling thread, as MemoryStore promises), by id.
std::vector<Instance> LoadAll(MemoryStore& store, MemoryVersion* version) {
  std::vector<Instance> loaded;
  const std::thread::id caller = std::this_thread::get_id();
  absl::StatusOr<MemoryVersion> at = store.LoadInstances([&](Instance i) {
    EXPECT_EQ(std::this_thread::get_id(), caller) << "instance " << i.id;
    loaded.push_back(std::move(i));
    return absl::OkStatus();
  });
  EXPECT_TRUE(at.ok()) << at.status();
  if (version != nullptr && at.ok()) *version = *at;
  std::sort(loaded.begin(), loaded.end(),
            [](const Instance& a, const Instance& b) { return a.id < b.id; });
  return loaded;
}

// The ids whose clouds LoadClouds visits, in its order.
std::vector<InstanceId> CloudIds(MemoryStore& store) {
  std::vector<InstanceId> ids;
  absl::Status loaded = store.LoadClouds([&](InstanceId id, PointCloud) {
    ids.push_back(id);
    return absl::OkStatus();
  });
  EXPECT_TRUE(loaded.ok()) << loaded;
  return ids;
}

// A store upgraded from the schema that kept each cloud in its instance's
// row (SQLite's 3, PostgreSQL's 1) holding `taught` (ids 1, 2, ...): every
// instance and cloud is there, a delete takes the cloud with it, and new
// instances are stored as usual.
void ExpectUpgradedWhole(MemoryStore& store,
                         const std::vector<Taught>& taught) {
  std::vector<Instance> loaded = LoadAll(store, nullptr);
  ASSERT_EQ(loaded.size(), taught.size());
  for (size_t i = 0; i < loaded.size(); ++i) {
    EXPECT_EQ(loaded[i].id, static_cast<InstanceId>(i + 1));
    EXPECT_EQ(loaded[i].label, taught[i].instance.label);
    EXPECT_EQ(loaded[i].view.shape, taught[i].instance.view.shape);
    EXPECT_EQ(loaded[i].view.color, taught[i].instance.view.color);
    EXPECT_EQ(loaded[i].provenance.robot_id,
              taught[i].instance.provenance.robot_id);
    absl::StatusOr<PointCloud> cloud = store.Cloud(loaded[i].id);
    ASSERT_TRUE(cloud.ok()) << cloud.status();
    EXPECT_EQ(cloud->xyz, taught[i].cloud.xyz);
    EXPECT_EQ(cloud->rgb, taught[i].cloud.rgb);
  }
  absl::StatusOr<std::vector<InstanceRecord>> listed = store.List({}, 0, 10);
  ASSERT_TRUE(listed.ok()) << listed.status();
  ASSERT_EQ(listed->size(), taught.size());
  EXPECT_EQ((*listed)[1].point_count,
            static_cast<int64_t>(taught[1].cloud.size()));
  ASSERT_TRUE(store.CommitDelete(1, LocalOperator()).ok());
  EXPECT_EQ(CloudIds(store), (std::vector<InstanceId>{2}));
  std::vector<Taught> more = {MakeInstance(7, "bowl", "c", 4)};
  ASSERT_TRUE(Insert(store, more).ok());
  EXPECT_GT(more[0].instance.id, 2);
  absl::StatusOr<PointCloud> cloud = store.Cloud(more[0].instance.id);
  ASSERT_TRUE(cloud.ok()) << cloud.status();
  EXPECT_EQ(cloud->xyz, more[0].cloud.xyz);
}

std::string MainFile(const TempDir& dir) {
  return dir.path() + "/" + SqliteMemoryStore::kFileName;
}
std::string CloudsFile(const std::string& data_dir) {
  return data_dir + "/" + SqliteMemoryStore::kCloudsFileName;
}
std::string CloudsFile(const TempDir& dir) { return CloudsFile(dir.path()); }

// The first column of the first row of `sql` on the SQLite file `path`, as
// text.
std::string Text(const std::string& path, const std::string& sql) {
  absl::StatusOr<std::unique_ptr<SqliteDatabase>> db =
      SqliteDatabase::Open(path, /*create=*/false);
  EXPECT_TRUE(db.ok()) << db.status();
  if (!db.ok()) return "";
  absl::StatusOr<SqliteStatement> query = SqliteStatement::Prepare(**db, sql);
  EXPECT_TRUE(query.ok()) << query.status();
  if (!query.ok()) return "";
  absl::StatusOr<bool> row = query->Step();
  EXPECT_TRUE(row.ok()) << row.status();
  return row.value_or(false) ? query->ColumnText(0) : "";
}

std::vector<Taught> OldInstances() {
  return {MakeInstance(1, "cup", "arm-1", 12),
          MakeInstance(2, "plate", "b", 30)};
}

std::string Hex(std::span<const uint8_t> bytes) {
  return absl::BytesToHexString(absl::string_view(
      reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

using MemoryStoreTest = StorageBackendTest;

TEST_P(MemoryStoreTest, ANewStoreHasNoConfigurationAndIsAtVersionZero) {
  Storage storage = Open();
  ASSERT_NE(storage.memory, nullptr);
  absl::StatusOr<std::optional<std::string>> configuration =
      storage.memory->Configuration();
  ASSERT_TRUE(configuration.ok());
  EXPECT_FALSE(configuration->has_value());
  MemoryVersion version = -1;
  EXPECT_TRUE(LoadAll(*storage.memory, &version).empty());
  EXPECT_EQ(version, 0);
  ASSERT_TRUE(storage.memory->SetConfiguration("descriptor=good bins=5").ok());
  EXPECT_EQ(**storage.memory->Configuration(), "descriptor=good bins=5");
}

TEST_P(MemoryStoreTest, CommittedInstancesComeBackWholeAfterReopen) {
  std::vector<Taught> taught = {MakeInstance(1, "cup", "arm-1", 12),
                                MakeInstance(2, "plate", "arm-2", 30),
                                MakeInstance(5, "cup", "arm-2", 0)};
  {
    Storage storage = Open();
    ASSERT_NE(storage.memory, nullptr);
    absl::StatusOr<MemoryVersion> version = Insert(*storage.memory, taught);
    ASSERT_TRUE(version.ok()) << version.status();
    EXPECT_EQ(*version, 3);  // one position per instance
    // Fresh ids, in order.
    EXPECT_LT(taught[0].instance.id, taught[1].instance.id);
    EXPECT_LT(taught[1].instance.id, taught[2].instance.id);
  }
  Storage storage = Open();
  MemoryVersion version = 0;
  std::vector<Instance> loaded = LoadAll(*storage.memory, &version);
  EXPECT_EQ(version, 3);
  ASSERT_EQ(loaded.size(), taught.size());
  for (size_t i = 0; i < loaded.size(); ++i) {
    const Instance& want = taught[i].instance;
    EXPECT_EQ(loaded[i].id, want.id);
    EXPECT_EQ(loaded[i].label, want.label);
    EXPECT_EQ(loaded[i].view.shape, want.view.shape);  // bit for bit
    EXPECT_EQ(loaded[i].view.color, want.view.color);
    EXPECT_EQ(loaded[i].provenance.robot_id, want.provenance.robot_id);
    EXPECT_EQ(loaded[i].provenance.unix_micros, want.provenance.unix_micros);
  }
  std::vector<PointCloud> clouds;
  ASSERT_TRUE(storage.memory
                  ->LoadClouds([&](InstanceId, PointCloud cloud) {
                    clouds.push_back(std::move(cloud));
                    return absl::OkStatus();
                  })
                  .ok());
  ASSERT_EQ(clouds.size(), 3u);
  EXPECT_EQ(clouds[1].xyz, taught[1].cloud.xyz);
  EXPECT_EQ(clouds[1].rgb, taught[1].cloud.rgb);
  absl::StatusOr<PointCloud> one = storage.memory->Cloud(taught[1].instance.id);
  ASSERT_TRUE(one.ok()) << one.status();
  EXPECT_EQ(one->xyz, taught[1].cloud.xyz);
  EXPECT_EQ(one->rgb, taught[1].cloud.rgb);
  EXPECT_EQ(one->size(), 30u);
  EXPECT_EQ(storage.memory->Cloud(999).status().code(),
            absl::StatusCode::kNotFound);
  // A visitor's error stops the load and comes back.
  EXPECT_EQ(
      storage.memory
          ->LoadInstances([](Instance) { return absl::DataLossError("stop"); })
          .status()
          .code(),
      absl::StatusCode::kDataLoss);
}

TEST_P(MemoryStoreTest, ListFiltersAndPages) {
  Storage storage = Open();
  ASSERT_NE(storage.memory, nullptr);
  std::vector<Taught> taught;
  for (int i = 1; i <= 7; ++i) {
    taught.push_back(
        MakeInstance(i, i % 2 ? "cup" : "fork", i <= 3 ? "arm-1" : "arm-2", i));
  }
  ASSERT_TRUE(Insert(*storage.memory, taught).ok());
  absl::StatusOr<std::vector<InstanceRecord>> cups =
      storage.memory->List({"cup", "", 0}, 0, 100);
  ASSERT_TRUE(cups.ok());
  ASSERT_EQ(cups->size(), 4u);  // 1 3 5 7
  EXPECT_EQ((*cups)[3].id, taught[6].instance.id);
  EXPECT_EQ((*cups)[3].point_count, 7);
  absl::StatusOr<std::vector<InstanceRecord>> page =
      storage.memory->List({"", "arm-2", 0}, taught[3].instance.id, 2);
  ASSERT_TRUE(page.ok());
  ASSERT_EQ(page->size(), 2u);
  EXPECT_EQ((*page)[0].id, taught[4].instance.id);
  EXPECT_EQ((*page)[1].id, taught[5].instance.id);
  EXPECT_EQ((*page)[0].provenance.robot_id, "arm-2");
  // One instance's row by its id; NotFound for an id never stored.
  absl::StatusOr<InstanceRecord> one =
      storage.memory->Record(taught[4].instance.id);
  ASSERT_TRUE(one.ok()) << one.status();
  EXPECT_EQ(one->id, taught[4].instance.id);
  EXPECT_EQ(one->label, "cup");
  EXPECT_EQ(one->point_count, 5);
  EXPECT_EQ(storage.memory->Record(taught[6].instance.id + 100).status().code(),
            absl::StatusCode::kNotFound);
}

// A view stored from a track keeps its session, track and frame stamp (the
// stamp bit for bit) in the record, the listing and after a reopen; every
// other instance has none.
TEST_P(MemoryStoreTest, ATrackViewKeepsWhereItWasSeen) {
  std::vector<Taught> taught = {MakeInstance(1, "cup", "arm-1", 3),
                                MakeInstance(2, "mug", "arm-1", 4),
                                MakeInstance(3, "mug", "arm-1", 5)};
  // Taught by arm-1 from arm-2's camera.
  const TrackOrigin desk{"arm-2", "arm-2.objmem.track", 7,
                         1766534400.123456789};
  const TrackOrigin later{"arm-2", "arm-2.objmem.track", 7, 0.25};
  taught[1].instance.provenance.track = desk;
  taught[2].instance.provenance.track = later;
  {
    Storage storage = Open();
    ASSERT_NE(storage.memory, nullptr);
    ASSERT_TRUE(Insert(*storage.memory, taught).ok());
  }
  Storage storage = Open();
  const auto track_of = [&](const Taught& t) {
    absl::StatusOr<InstanceRecord> record =
        storage.memory->Record(t.instance.id);
    EXPECT_TRUE(record.ok()) << record.status();
    return record.ok() ? record->provenance.track : std::nullopt;
  };
  EXPECT_EQ(track_of(taught[0]), std::nullopt);
  EXPECT_EQ(track_of(taught[1]), desk);
  EXPECT_EQ(track_of(taught[2]), later);
  absl::StatusOr<std::vector<InstanceRecord>> listed =
      storage.memory->List({"mug", "", 0}, 0, 10);
  ASSERT_TRUE(listed.ok()) << listed.status();
  ASSERT_EQ(listed->size(), 2u);
  EXPECT_EQ((*listed)[0].provenance.track, desk);
  EXPECT_EQ((*listed)[1].provenance.track, later);
}

// A memory stored before track origins (SQLite schema 10, PostgreSQL 7)
// is upgraded: its instances have none, and new track views keep theirs.
TEST_P(MemoryStoreTest, AMemoryFromBeforeTrackOriginsIsUpgraded) {
  std::vector<Taught> old = {MakeInstance(1, "cup", "arm-1", 3)};
  {
    Storage storage = Open();
    ASSERT_NE(storage.memory, nullptr);
    ASSERT_TRUE(Insert(*storage.memory, old).ok());
  }
  ExecuteOnClosedStore(
      "ALTER TABLE instances DROP COLUMN track_robot_id;"
      "ALTER TABLE instances DROP COLUMN track_session;"
      "ALTER TABLE instances DROP COLUMN track_id;"
      "ALTER TABLE instances DROP COLUMN track_stamp;"
      "PRAGMA user_version = 10;",
      "ALTER TABLE instances DROP COLUMN track_robot_id, DROP COLUMN "
      "track_session,"
      " DROP COLUMN track_id, DROP COLUMN track_stamp;"
      "UPDATE meta SET value = '7' WHERE key = 'schema_version';");
  Storage upgraded = Open();
  ASSERT_NE(upgraded.memory, nullptr);
  absl::StatusOr<InstanceRecord> record =
      upgraded.memory->Record(old[0].instance.id);
  ASSERT_TRUE(record.ok()) << record.status();
  EXPECT_EQ(record->label, "cup");
  EXPECT_EQ(record->provenance.track, std::nullopt);
  std::vector<Taught> taught = {MakeInstance(2, "mug", "arm-1", 3)};
  taught[0].instance.provenance.track = TrackOrigin{"arm-2", "s", 1, 2.5};
  ASSERT_TRUE(Insert(*upgraded.memory, taught).ok());
  EXPECT_EQ(upgraded.memory->Record(taught[0].instance.id)->provenance.track,
            (TrackOrigin{"arm-2", "s", 1, 2.5}));
}

TEST_P(MemoryStoreTest, RemovalsAreLoggedAndIdsAreNeverReused) {
  std::vector<Taught> taught = {MakeInstance(1, "cup", "a", 3),
                                MakeInstance(2, "cup", "a", 3),
                                MakeInstance(3, "fork", "a", 3)};
  InstanceId largest = 0;
  {
    Storage storage = Open();
    ASSERT_NE(storage.memory, nullptr);
    ASSERT_TRUE(Insert(*storage.memory, taught).ok());
    largest = taught[2].instance.id;
    absl::StatusOr<Removal> removed =
        storage.memory->CommitDelete(taught[2].instance.id, LocalOperator());
    ASSERT_TRUE(removed.ok()) << removed.status();
    EXPECT_EQ(removed->version, 4);
    EXPECT_EQ(removed->removed, std::vector<InstanceId>{taught[2].instance.id});
    EXPECT_EQ(
        storage.memory->CommitDelete(taught[2].instance.id, LocalOperator())
            .status()
            .code(),
        absl::StatusCode::kNotFound);
    // The cloud goes with its instance.
    EXPECT_EQ(storage.memory->Cloud(taught[2].instance.id).status().code(),
              absl::StatusCode::kNotFound);
    EXPECT_EQ(CloudIds(*storage.memory),
              (std::vector<InstanceId>{taught[0].instance.id,
                                       taught[1].instance.id}));
    EXPECT_EQ(
        storage.memory->CommitForget("plate", LocalOperator()).status().code(),
        absl::StatusCode::kNotFound);
  }
  Storage storage = Open();
  std::vector<Taught> more = {MakeInstance(4, "cup", "a", 3)};
  ASSERT_TRUE(Insert(*storage.memory, more).ok());
  EXPECT_GT(more[0].instance.id, largest);
  absl::StatusOr<Removal> forgotten =
      storage.memory->CommitForget("cup", LocalOperator());
  ASSERT_TRUE(forgotten.ok());
  EXPECT_EQ(forgotten->version, 6);
  EXPECT_EQ(forgotten->removed, (std::vector<InstanceId>{taught[0].instance.id,
                                                         taught[1].instance.id,
                                                         more[0].instance.id}));
  EXPECT_TRUE(storage.memory->List({}, 0, 10)->empty());
  EXPECT_TRUE(CloudIds(*storage.memory).empty());

  // The log: inserts 1-3, delete 4, insert 5, forget 6, in order; an insert
  // removed later comes without its instance.
  absl::StatusOr<std::vector<LoggedChange>> log =
      storage.memory->ReadLog({0, 100, false});
  ASSERT_TRUE(log.ok()) << log.status();
  ASSERT_EQ(log->size(), 6u);
  for (size_t i = 0; i < log->size(); ++i) {
    EXPECT_EQ((*log)[i].version, static_cast<MemoryVersion>(i + 1));
    if ((*log)[i].kind == LoggedChange::Kind::kInsert) {
      EXPECT_FALSE((*log)[i].inserted.has_value());
    }
  }
  EXPECT_EQ((*log)[3].kind, LoggedChange::Kind::kDelete);
  EXPECT_EQ((*log)[5].kind, LoggedChange::Kind::kForget);
  EXPECT_EQ((*log)[5].removed, forgotten->removed);
  absl::StatusOr<std::vector<LoggedChange>> tail =
      storage.memory->ReadLog({4, 1, false});
  ASSERT_TRUE(tail.ok());
  ASSERT_EQ(tail->size(), 1u);
  EXPECT_EQ((*tail)[0].version, 5);
}

TEST_P(MemoryStoreTest, TheLogCarriesEachInsertedInstance) {
  Storage storage = Open();
  ASSERT_NE(storage.memory, nullptr);
  std::vector<Taught> taught = {MakeInstance(7, "cup", "arm-7", 4)};
  ASSERT_TRUE(Insert(*storage.memory, taught).ok());
  absl::StatusOr<std::vector<LoggedChange>> log =
      storage.memory->ReadLog({0, 10, false});
  ASSERT_TRUE(log.ok());
  ASSERT_EQ(log->size(), 1u);
  ASSERT_TRUE((*log)[0].inserted.has_value());
  const Instance& logged = *(*log)[0].inserted;
  EXPECT_EQ(logged.id, taught[0].instance.id);
  EXPECT_EQ(logged.label, "cup");
  EXPECT_EQ(logged.view.shape, taught[0].instance.view.shape);
  EXPECT_EQ(logged.view.color, taught[0].instance.view.color);
  EXPECT_EQ(logged.provenance.robot_id, "arm-7");
}

OBJMEM_STORAGE_BACKENDS(MemoryStoreTest);

// A commit can read the log in its own round trip: what another replica
// committed before it (with its instances) and its own changes (without
// theirs: it has them), as ReadLog would right after.
TEST(PostgresLogTest, ACommitReadsTheLogInItsRoundTrip) {
  OBJMEM_START_POSTGRES(postgres);
  StorageLocation location;
  location.database = postgres->Uri();
  absl::StatusOr<Storage> first = OpenStorage(location, "replica-a");
  absl::StatusOr<Storage> second = OpenStorage(location, "replica-b");
  ASSERT_TRUE(first.ok() && second.ok());
  std::vector<Taught> theirs = {MakeInstance(1, "cup", "arm-1", 4),
                                MakeInstance(2, "cup", "arm-1", 4)};
  ASSERT_TRUE(Insert(*first->memory, theirs).ok());
  Taught mine = MakeInstance(3, "fork", "arm-2", 5);
  const Insertion insertion{&mine.instance, &mine.cloud};
  absl::StatusOr<Inserted> inserted = second->memory->CommitInserts(
      {&insertion, 1}, LogRead{0, 100, /*with_own_instances=*/false});
  ASSERT_TRUE(inserted.ok()) << inserted.status();
  ASSERT_TRUE(inserted->log.has_value());
  ASSERT_EQ(inserted->log->size(), 3u);
  EXPECT_EQ((*inserted->log)[2].version, inserted->last);
  ASSERT_TRUE((*inserted->log)[0].inserted.has_value());
  EXPECT_EQ((*inserted->log)[0].inserted->label, "cup");
  EXPECT_FALSE((*inserted->log)[2].inserted.has_value()) << "its own";
  // From a position on, and with its own instances.
  inserted = second->memory->CommitInserts(
      {&insertion, 1}, LogRead{2, 100, /*with_own_instances=*/true});
  ASSERT_TRUE(inserted.ok()) << inserted.status();
  ASSERT_EQ(inserted->log->size(), 2u);
  ASSERT_TRUE((*inserted->log)[1].inserted.has_value());
  EXPECT_EQ((*inserted->log)[1].inserted->label, "fork");
  // Without a read, none.
  inserted = second->memory->CommitInserts({&insertion, 1});
  ASSERT_TRUE(inserted.ok());
  EXPECT_FALSE(inserted->log.has_value());
}

// The proof of "no replica ever skips a committed change": four writers, each
// with its own connections (as four replicas), commit as fast as they can
// while a reader follows the log by position. The reader must see positions
// 1, 2, 3, ... with no gap, and in the end every committed change.
TEST(PostgresLogTest, ConcurrentWritersNeverMakeAReaderSkip) {
  OBJMEM_START_POSTGRES(postgres);
  const std::string uri = postgres->Uri();
  StorageLocation location;
  location.database = uri;
  constexpr int kWriters = 4;
  constexpr int kCommitsEach = 150;
  std::vector<std::unique_ptr<MemoryStore>> stores;
  for (int w = 0; w < kWriters + 1; ++w) {
    absl::StatusOr<Storage> storage = OpenStorage(location);
    ASSERT_TRUE(storage.ok()) << storage.status();
    stores.push_back(std::move(storage->memory));
  }
  std::atomic<int> writers_done = 0;
  std::vector<std::thread> writers;
  for (int w = 0; w < kWriters; ++w) {
    writers.emplace_back([&, w] {
      for (int c = 0; c < kCommitsEach; ++c) {
        // Batches of 1 to 3, as group commit makes them.
        std::vector<Taught> taught;
        for (int k = 0; k <= c % 3; ++k) {
          taught.push_back(MakeInstance(c, "cup", absl::StrCat("w", w), 50));
        }
        EXPECT_TRUE(Insert(*stores[w], taught).ok());
      }
      ++writers_done;
    });
  }
  MemoryVersion last = 0;
  int gaps = 0;
  while (true) {
    const bool finished = writers_done == kWriters;
    absl::StatusOr<std::vector<LoggedChange>> changes =
        stores[kWriters]->ReadLog({last, 1000, false});
    ASSERT_TRUE(changes.ok()) << changes.status();
    for (const LoggedChange& change : *changes) {
      if (change.version != last + 1) ++gaps;
      last = change.version;
    }
    if (finished && changes->empty()) break;
  }
  for (std::thread& writer : writers) writer.join();
  EXPECT_EQ(gaps, 0);
  const int committed = kWriters * (kCommitsEach / 3) * (1 + 2 + 3);
  EXPECT_EQ(last, committed);
}

TEST(PostgresStoreTest, BadAddressesAreClearErrors) {
  StorageLocation location;
  location.database = "postgresql://objmem@127.0.0.1:notaport/x";
  absl::StatusOr<Storage> bad = OpenStorage(location);
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument)
      << bad.status();
  location.database = "mysql://objmem@127.0.0.1/x";
  EXPECT_EQ(OpenStorage(location).status().code(),
            absl::StatusCode::kInvalidArgument);
  // Nothing listens on port 1: refused, not timed out (a wait for the
  // timeout would end with libpq's "timeout expired"), naming the host.
  location.database = "postgresql://objmem:secret@127.0.0.1:1/objmem";
  location.connect_timeout = std::chrono::seconds(60);
  absl::StatusOr<Storage> absent = OpenStorage(location);
  EXPECT_EQ(absent.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_NE(absent.status().message().find("refused"), std::string::npos)
      << absent.status();
  EXPECT_NE(absent.status().message().find("127.0.0.1:1"), std::string::npos)
      << absent.status();
  EXPECT_EQ(absent.status().message().find("secret"), std::string::npos)
      << "the password must never be shown: " << absent.status();
}

// Issue 23 §2: the database has credentials. Without the password (no
// PGPASSFILE) or with a wrong one the connection is refused, and the error
// names the server, never the password; with the right one in the URI it
// opens (the tests otherwise pass it through PGPASSFILE only).
TEST(PostgresStoreTest, AConnectionWithoutThePasswordIsRefused) {
  OBJMEM_START_POSTGRES(postgres);
  const std::string uri = postgres->Uri();  // created with the password file
  const std::string file = std::getenv("PGPASSFILE");
  unsetenv("PGPASSFILE");
  StorageLocation location;
  location.database = uri;
  location.connect_timeout = std::chrono::seconds(5);
  absl::StatusOr<Storage> refused = OpenStorage(location);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("password"), std::string::npos)
      << refused.status();
  const std::string host = absl::StrCat("127.0.0.1:", postgres->port());
  location.database =
      absl::StrCat("postgresql://objmem:wrong-password@", host, "/objmem");
  refused = OpenStorage(location);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("password authentication failed"),
            std::string::npos)
      << refused.status();
  EXPECT_EQ(refused.status().message().find("wrong-password"),
            std::string::npos)
      << "the password must never be shown: " << refused.status();
  location.database = absl::StrCat("postgresql://objmem:", postgres->password(),
                                   "@", host, "/objmem");
  absl::StatusOr<Storage> opened = OpenStorage(location);
  setenv("PGPASSFILE", file.c_str(), 1);
  ASSERT_TRUE(opened.ok()) << opened.status();
  EXPECT_EQ(opened->memory->location().find(postgres->password()),
            std::string::npos);
}

TEST(PostgresStoreTest, ANewerSchemaIsRefused) {
  OBJMEM_START_POSTGRES(postgres);
  StorageLocation location;
  location.database = postgres->Uri();
  ASSERT_TRUE(OpenStorage(location).ok());
  postgres->Psql("objmem",
                 "UPDATE meta SET value = '99' WHERE key = 'schema_version'");
  absl::StatusOr<Storage> newer = OpenStorage(location);
  EXPECT_EQ(newer.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(newer.status().message().find("newer"), std::string::npos)
      << newer.status();
}

TEST(PostgresStoreTest, ASchema1DatabaseIsUpgradedWithItsClouds) {
  OBJMEM_START_POSTGRES(postgres);
  StorageLocation location;
  location.database = postgres->Uri();
  ASSERT_TRUE(OpenStorage(location).ok());
  // Back to schema 1's instances table, with two instances in it.
  std::string sql =
      "ALTER TABLE tokens DROP COLUMN last_used_unix_micros,"
      " DROP COLUMN expires_unix_micros, DROP COLUMN max_calls_in_flight,"
      " DROP COLUMN max_millicalls_per_second;"
      "DROP TABLE review; DROP FUNCTION objmem_answer_review;"
      "DROP TABLE audit; DROP TABLE sightings; DROP TABLE clouds;"
      "DROP TABLE instances;"
      "CREATE TABLE instances (id bigint PRIMARY KEY, label text NOT NULL,"
      " robot_id text NOT NULL, created_unix_micros bigint NOT NULL,"
      " event smallint NOT NULL, shape bytea NOT NULL, color bytea NOT NULL,"
      " point_count integer NOT NULL, cloud_xyz bytea NOT NULL,"
      " cloud_rgb bytea NOT NULL);"
      "CREATE INDEX instances_by_label ON instances(label, id);"
      "CREATE INDEX instances_by_robot ON instances(robot_id, id);"
      "UPDATE meta SET value = '1' WHERE key = 'schema_version';"
      "SELECT setval('instance_ids', 2);";
  const std::vector<Taught> taught = OldInstances();
  for (size_t i = 0; i < taught.size(); ++i) {
    const Instance& instance = taught[i].instance;
    const PointCloud& cloud = taught[i].cloud;
    absl::StrAppend(
        &sql, "INSERT INTO instances VALUES (", i + 1, ", '", instance.label,
        "', '", instance.provenance.robot_id, "', ",
        instance.provenance.unix_micros, ", 0, '\\x",
        Hex(AsBytes(std::span<const float>(instance.view.shape))), "', '\\x",
        Hex(AsBytes(std::span<const float>(instance.view.color))), "', ",
        cloud.size(), ", '\\x", Hex(AsBytes(std::span<const float>(cloud.xyz))),
        "', '\\x", Hex(cloud.rgb), "');");
  }
  const std::string output = postgres->Psql("objmem", sql);
  ASSERT_EQ(output.find("ERROR"), std::string::npos) << output;
  absl::StatusOr<Storage> upgraded = OpenStorage(location);
  ASSERT_TRUE(upgraded.ok()) << upgraded.status();
  EXPECT_EQ(postgres->Psql("objmem",
                           "SELECT value FROM meta WHERE key = "
                           "'schema_version'"),
            absl::StrCat(PostgresMemoryStore::kSchemaVersion, "\n"));
  ExpectUpgradedWhole(*upgraded->memory, taught);
}

TEST(PostgresStoreTest, BackupIsLeftToPostgresTools) {
  OBJMEM_START_POSTGRES(postgres);
  StorageLocation location;
  location.database = postgres->Uri();
  absl::StatusOr<Storage> storage = OpenStorage(location);
  ASSERT_TRUE(storage.ok());
  absl::StatusOr<MemoryStore::BackupSummary> backup =
      storage->memory->Backup("/tmp/x.db");
  EXPECT_EQ(backup.status().code(), absl::StatusCode::kUnimplemented);
  EXPECT_NE(backup.status().message().find("pg_dump"), std::string::npos);
}

// A full file (the quota stands in for a full disk: SQLite reports both as
// SQLITE_FULL) is ResourceExhausted at the store itself, naming the cause,
// and the refused commit leaves nothing: what was committed before reads
// back whole, and the next ids continue from it.
TEST(SqliteStoreTest, AFullFileIsResourceExhaustedAndKeepsNothingOfTheCommit) {
  TempDir dir;
  absl::StatusOr<std::unique_ptr<SqliteMemoryStore>> store =
      SqliteMemoryStore::Open(dir.path(), /*max_bytes=*/256 << 10);
  ASSERT_TRUE(store.ok()) << store.status();
  absl::Status refused;
  size_t committed = 0;
  for (int i = 0; i < 10'000 && refused.ok(); ++i) {
    std::vector<Taught> one = {MakeInstance(i, "cup", "filler", 2000)};
    absl::StatusOr<MemoryVersion> version = Insert(**store, one);
    if (version.ok()) {
      ++committed;
    } else {
      refused = version.status();
    }
  }
  ASSERT_FALSE(refused.ok()) << "the quota never filled";
  EXPECT_EQ(refused.code(), absl::StatusCode::kResourceExhausted) << refused;
  EXPECT_NE(refused.message().find("full"), std::string::npos) << refused;
  ASSERT_GT(committed, 0u);
  absl::StatusOr<std::vector<InstanceRecord>> listed =
      (*store)->List({}, 0, 100'000);
  ASSERT_TRUE(listed.ok()) << listed.status();
  EXPECT_EQ(listed->size(), committed);
  EXPECT_TRUE((*store)->Cloud(listed->back().id).ok());
  // The quota is the two files' together.
  ASSERT_TRUE((*store)->Close().ok());
  EXPECT_LE(std::filesystem::file_size(MainFile(dir)) +
                std::filesystem::file_size(CloudsFile(dir)),
            256u << 10);
  EXPECT_GT(std::filesystem::file_size(CloudsFile(dir)), 128u << 10);
}

TEST(SqliteStoreTest, BackupRefusesBadDestinations) {
  TempDir dir;
  absl::StatusOr<std::unique_ptr<SqliteMemoryStore>> store =
      SqliteMemoryStore::Open(dir.path());
  ASSERT_TRUE(store.ok());
  EXPECT_EQ((*store)->Backup("relative.db").status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(
      (*store)->Backup(dir.path() + "/no/such/folder/x.db").status().code(),
      absl::StatusCode::kNotFound);
  EXPECT_EQ((*store)->Backup((*store)->location()).status().code(),
            absl::StatusCode::kInvalidArgument);
  std::vector<Taught> taught = {MakeInstance(1, "cup", "a", 3)};
  ASSERT_TRUE(Insert(**store, taught).ok());
  absl::StatusOr<MemoryStore::BackupSummary> backup =
      (*store)->Backup(dir.path() + "/copy.db");
  ASSERT_TRUE(backup.ok()) << backup.status();
  EXPECT_EQ(backup->instance_count, 1);
  EXPECT_GT(backup->bytes, 0);
  EXPECT_EQ((*store)->Backup(dir.path() + "/copy.db").status().code(),
            absl::StatusCode::kAlreadyExists);
}

// A load reads spans of the ids on several connections at once. Every
// instance of a store with gaps in its ids comes back once and whole; a
// visitor's error stops the load at once, readers waiting for room in the
// queue included (the store holds more than the queue); and a row that
// cannot be decoded is an error that names it.
TEST(SqliteStoreTest, ALoadReadsOnSeveralConnectionsAndVisitsEachOnce) {
  TempDir dir;
  absl::StatusOr<std::unique_ptr<SqliteMemoryStore>> store =
      SqliteMemoryStore::Open(dir.path());
  ASSERT_TRUE(store.ok()) << store.status();
  std::vector<Taught> taught;
  for (int i = 0; i < 12000; ++i) {
    taught.push_back(MakeInstance(i, absl::StrCat("c", i % 5), "r", 1));
  }
  ASSERT_TRUE(Insert(**store, taught).ok());
  ASSERT_TRUE((*store)->CommitForget("c2", LocalOperator()).ok());
  ASSERT_TRUE((*store)->CommitForget("c4", LocalOperator()).ok());
  MemoryVersion version = 0;
  const std::vector<Instance> loaded = LoadAll(**store, &version);
  EXPECT_EQ(version, 12002);
  std::map<InstanceId, const Instance*> by_id;
  for (const Instance& instance : loaded) {
    EXPECT_TRUE(by_id.emplace(instance.id, &instance).second)
        << "instance " << instance.id << " twice";
  }
  ASSERT_EQ(by_id.size(), 7200u);
  for (const Taught& t : taught) {
    const auto it = by_id.find(t.instance.id);
    if (t.instance.label == "c2" || t.instance.label == "c4") {
      EXPECT_EQ(it, by_id.end()) << t.instance.id;
      continue;
    }
    ASSERT_NE(it, by_id.end()) << t.instance.id;
    EXPECT_EQ(it->second->label, t.instance.label);
    EXPECT_EQ(it->second->view.shape, t.instance.view.shape);
    EXPECT_EQ(it->second->view.color, t.instance.view.color);
    EXPECT_EQ(it->second->provenance.unix_micros,
              t.instance.provenance.unix_micros);
  }
  int visits = 0;
  const absl::StatusOr<MemoryVersion> stopped =
      (*store)->LoadInstances([&](Instance) {
        return ++visits == 10 ? absl::DataLossError("stop") : absl::OkStatus();
      });
  EXPECT_EQ(stopped.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_EQ(visits, 10);
  {
    absl::StatusOr<std::unique_ptr<SqliteDatabase>> db = SqliteDatabase::Open(
        dir.path() + "/" + SqliteMemoryStore::kFileName, /*create=*/false);
    ASSERT_TRUE(db.ok()) << db.status();
    ASSERT_TRUE(
        (*db)->Execute("UPDATE instances SET event = 7 WHERE id = 9001").ok());
  }
  const absl::StatusOr<MemoryVersion> damaged =
      (*store)->LoadInstances([](Instance) { return absl::OkStatus(); });
  EXPECT_EQ(damaged.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(damaged.status().message().find("instance 9001: learning event"),
            std::string::npos)
      << damaged.status();
  // The writer's lock is free again: the store still takes writes.
  std::vector<Taught> more = {MakeInstance(1, "cup", "r", 1)};
  EXPECT_TRUE(Insert(**store, more).ok());
}

TEST(SqliteStoreTest, ASchema3FileIsUpgradedWithItsClouds) {
  TempDir dir;
  ASSERT_TRUE(SqliteMemoryStore::Open(dir.path()).ok());
  const std::vector<Taught> taught = OldInstances();
  {
    // Back to schema 3's instances table, with two instances in it.
    absl::StatusOr<std::unique_ptr<SqliteDatabase>> db = SqliteDatabase::Open(
        dir.path() + "/" + SqliteMemoryStore::kFileName, /*create=*/false);
    ASSERT_TRUE(db.ok()) << db.status();
    ASSERT_TRUE(
        (*db)
            ->Execute(
                "ALTER TABLE tokens DROP COLUMN last_used_unix_micros;"
                "ALTER TABLE tokens DROP COLUMN expires_unix_micros;"
                "ALTER TABLE tokens DROP COLUMN max_calls_in_flight;"
                "ALTER TABLE tokens DROP COLUMN max_millicalls_per_second;"
                "DROP TABLE review; DROP TABLE audit; DROP TABLE sightings;"
                "DROP TABLE instances;"
                "CREATE TABLE instances (id INTEGER PRIMARY KEY,"
                " label TEXT NOT NULL, robot_id TEXT NOT NULL,"
                " created_unix_micros INTEGER NOT NULL,"
                " event INTEGER NOT NULL, shape BLOB NOT NULL,"
                " color BLOB NOT NULL, point_count INTEGER NOT NULL,"
                " cloud_xyz BLOB NOT NULL, cloud_rgb BLOB NOT NULL);"
                "CREATE INDEX instances_by_label ON instances(label, "
                "id);"
                "CREATE INDEX instances_by_robot ON instances(robot_id,"
                " id);"
                "PRAGMA user_version = 3;")
            .ok());
    absl::StatusOr<SqliteStatement> insert = SqliteStatement::Prepare(
        **db,
        "INSERT INTO instances VALUES(?1, ?2, ?3, ?4, 0, ?5, ?6, ?7, ?8, ?9)");
    ASSERT_TRUE(insert.ok()) << insert.status();
    for (size_t i = 0; i < taught.size(); ++i) {
      const Instance& instance = taught[i].instance;
      const PointCloud& cloud = taught[i].cloud;
      insert->BindInt(1, static_cast<int64_t>(i + 1));
      insert->BindText(2, instance.label);
      insert->BindText(3, instance.provenance.robot_id);
      insert->BindInt(4, instance.provenance.unix_micros);
      insert->BindBlob(5, AsBytes(std::span<const float>(instance.view.shape)));
      insert->BindBlob(6, AsBytes(std::span<const float>(instance.view.color)));
      insert->BindInt(7, static_cast<int64_t>(cloud.size()));
      insert->BindBlob(8, AsBytes(std::span<const float>(cloud.xyz)));
      insert->BindBlob(9, std::span<const uint8_t>(cloud.rgb));
      ASSERT_TRUE(insert->Run().ok());
    }
  }
  // A folder of schema 3 had no clouds file.
  ASSERT_TRUE(std::filesystem::remove(CloudsFile(dir)));
  absl::StatusOr<std::unique_ptr<SqliteMemoryStore>> upgraded =
      SqliteMemoryStore::Open(dir.path());
  ASSERT_TRUE(upgraded.ok()) << upgraded.status();
  ExpectUpgradedWhole(**upgraded, taught);
  // The clouds went to their own file, and the main file kept none. The
  // upgrade ran under a rollback journal; both files are back in WAL.
  EXPECT_EQ(Text(MainFile(dir),
                 "SELECT COUNT(*) FROM sqlite_master WHERE name = 'clouds'"),
            "0");
  EXPECT_EQ(Text(CloudsFile(dir), "SELECT COUNT(*) FROM clouds"), "2");
  for (const std::string& file : {MainFile(dir), CloudsFile(dir)}) {
    EXPECT_EQ(Text(file, "PRAGMA journal_mode"), "wal") << file;
    EXPECT_FALSE(std::filesystem::exists(file + "-journal")) << file;
  }
}

// A write that a kill interrupts between its two files' commits: an
// insert's clouds without their descriptors, or a removal logged whose
// clouds are still there. Neither shows (a cloud reads only with its
// instance) and the next open sweeps both, so clouds.db holds exactly the
// memory's instances' clouds.
TEST(SqliteStoreTest, WhatAKillLeavesBetweenTheTwoFilesIsSwept) {
  TempDir dir;
  std::vector<Taught> taught = {MakeInstance(1, "cup", "a", 3),
                                MakeInstance(2, "cup", "a", 4),
                                MakeInstance(3, "plate", "a", 5)};
  {
    absl::StatusOr<std::unique_ptr<SqliteMemoryStore>> store =
        SqliteMemoryStore::Open(dir.path());
    ASSERT_TRUE(store.ok()) << store.status();
    ASSERT_TRUE(Insert(**store, taught).ok());
    ASSERT_TRUE(
        (*store)->CommitDelete(taught[0].instance.id, LocalOperator()).ok());
    ASSERT_TRUE((*store)->Close().ok());
  }
  {
    // The deleted instance's cloud back, the sweep's mark before the
    // delete, and two orphans past the last id.
    absl::StatusOr<std::unique_ptr<SqliteDatabase>> clouds =
        SqliteDatabase::Open(CloudsFile(dir), /*create=*/false);
    ASSERT_TRUE(clouds.ok()) << clouds.status();
    ASSERT_TRUE((*clouds)
                    ->Execute("INSERT INTO clouds VALUES(1, x'', x''),"
                              "(4, x'', x''), (5, x'', x'');"
                              "UPDATE meta SET value = 3 "
                              "WHERE key = 'swept_through'")
                    .ok());
  }
  absl::StatusOr<std::unique_ptr<SqliteMemoryStore>> store =
      SqliteMemoryStore::Open(dir.path());
  ASSERT_TRUE(store.ok()) << store.status();
  EXPECT_EQ(Text(CloudsFile(dir), "SELECT group_concat(id) FROM clouds"),
            "2,3");
  EXPECT_EQ(CloudIds(**store), (std::vector<InstanceId>{2, 3}));
  EXPECT_EQ((*store)->Cloud(1).status().code(), absl::StatusCode::kNotFound);
  // The next insert takes the orphans' first id with its own cloud.
  std::vector<Taught> more = {MakeInstance(4, "bowl", "a", 6)};
  ASSERT_TRUE(Insert(**store, more).ok());
  EXPECT_EQ(more[0].instance.id, 4);
  absl::StatusOr<PointCloud> cloud = (*store)->Cloud(4);
  ASSERT_TRUE(cloud.ok()) << cloud.status();
  EXPECT_EQ(cloud->xyz, more[0].cloud.xyz);
}

// A memory whose clouds file is gone is refused by name, and no empty one
// takes its place (which would pass the next start); a new memory's
// folder, or an old one's, makes its clouds file.
TEST(SqliteStoreTest, AMissingCloudsFileIsRefusedByName) {
  TempDir dir;
  {
    absl::StatusOr<std::unique_ptr<SqliteMemoryStore>> store =
        SqliteMemoryStore::Open(dir.path());
    ASSERT_TRUE(store.ok()) << store.status();
    std::vector<Taught> taught = {MakeInstance(1, "cup", "a", 3)};
    ASSERT_TRUE(Insert(**store, taught).ok());
    ASSERT_TRUE((*store)->Close().ok());
  }
  ASSERT_TRUE(std::filesystem::remove(CloudsFile(dir)));
  for (int attempt = 0; attempt < 2; ++attempt) {
    absl::StatusOr<std::unique_ptr<SqliteMemoryStore>> store =
        SqliteMemoryStore::Open(dir.path());
    EXPECT_EQ(store.status().code(), absl::StatusCode::kFailedPrecondition);
    EXPECT_NE(store.status().message().find(CloudsFile(dir) + " is missing"),
              std::string::npos)
        << store.status();
    EXPECT_FALSE(std::filesystem::exists(CloudsFile(dir)));
  }
}

// A backup is one file: the memory as of the call, its clouds inside. A
// server opened on a folder holding it as objmem.db has every instance and
// cloud, and moves the clouds out, replacing whatever clouds.db the folder
// held (here a stale one of another memory).
TEST(SqliteStoreTest, ABackupRestoresWholeOverAStaleCloudsFile) {
  TempDir dir;
  std::vector<Taught> taught = {MakeInstance(1, "cup", "a", 3),
                                MakeInstance(2, "plate", "b", 4),
                                MakeInstance(3, "bowl", "c", 5)};
  const std::string copy = dir.path() + "/copy.db";
  {
    absl::StatusOr<std::unique_ptr<SqliteMemoryStore>> store =
        SqliteMemoryStore::Open(dir.path() + "/live");
    ASSERT_TRUE(store.ok()) << store.status();
    ASSERT_TRUE(Insert(**store, taught).ok());
    ASSERT_TRUE(
        (*store)->CommitDelete(taught[1].instance.id, LocalOperator()).ok());
    absl::StatusOr<MemoryStore::BackupSummary> backup = (*store)->Backup(copy);
    ASSERT_TRUE(backup.ok()) << backup.status();
    EXPECT_EQ(backup->instance_count, 2);
    EXPECT_EQ(backup->bytes,
              static_cast<int64_t>(std::filesystem::file_size(copy)));
    // Later writes are not in it.
    std::vector<Taught> later = {MakeInstance(9, "late", "a", 2)};
    ASSERT_TRUE(Insert(**store, later).ok());
  }
  EXPECT_EQ(Text(copy, "SELECT group_concat(id) FROM clouds"), "1,3");
  const std::string restored = dir.path() + "/restored";
  {
    absl::StatusOr<std::unique_ptr<SqliteMemoryStore>> other =
        SqliteMemoryStore::Open(restored);
    ASSERT_TRUE(other.ok()) << other.status();
    std::vector<Taught> stale = {
        MakeInstance(5, "stale", "z", 7), MakeInstance(6, "stale", "z", 7),
        MakeInstance(7, "stale", "z", 7), MakeInstance(8, "stale", "z", 7)};
    ASSERT_TRUE(Insert(**other, stale).ok());
    ASSERT_TRUE((*other)->Close().ok());
  }
  std::filesystem::remove(restored + "/objmem.db");
  std::filesystem::copy_file(copy, restored + "/objmem.db");
  absl::StatusOr<std::unique_ptr<SqliteMemoryStore>> store =
      SqliteMemoryStore::Open(restored);
  ASSERT_TRUE(store.ok()) << store.status();
  const std::vector<Instance> loaded = LoadAll(**store, nullptr);
  ASSERT_EQ(loaded.size(), 2u);
  for (const Taught* t : {&taught[0], &taught[2]}) {
    absl::StatusOr<PointCloud> cloud = (*store)->Cloud(t->instance.id);
    ASSERT_TRUE(cloud.ok()) << cloud.status();
    EXPECT_EQ(cloud->xyz, t->cloud.xyz);
    EXPECT_EQ(cloud->rgb, t->cloud.rgb);
  }
  EXPECT_EQ(Text(CloudsFile(restored), "SELECT group_concat(id) FROM clouds"),
            "1,3");
  EXPECT_EQ(Text(restored + "/objmem.db",
                 "SELECT COUNT(*) FROM sqlite_master WHERE name = 'clouds'"),
            "0");
}

}  // namespace
}  // namespace objmem::storage
