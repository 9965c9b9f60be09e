// Issue 6 §4: the server against a full disk, a read-only database and a
// corrupt one — the real binary on real SQLite files.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "absl/strings/str_cat.h"
#include "storage/sqlite_database.h"
#include "tests/server/server_test_support.h"
#include "tests/test_data.h"

namespace objmem {
namespace {

using client::MemoryClient;
using testing::ReadTextFile;
using testing::SampleCloud;
using testing::ServerProcess;
using testing::TempDir;

// A memory of `count` taught views in DATA, left by a clean stop.
void TeachThenStop(const std::string& data, int count) {
  ServerProcess server(data);
  ASSERT_TRUE(server.WaitForPort(std::chrono::seconds(10)));
  MemoryClient client(server.address(), "teacher");
  ASSERT_TRUE(client.WaitUntilServing(std::chrono::seconds(10)).ok());
  for (int i = 0; i < count; ++i) {
    ASSERT_TRUE(client.Teach("cup", SampleCloud("cup", i % 2)).ok());
  }
  EXPECT_EQ(server.Stop(SIGTERM, std::chrono::seconds(10)), 0);
}

// Teaches `cloud` until a Teach is refused (2,000 at most), each
// acknowledged id into `acknowledged`; returns the refusal (OK if none).
absl::Status TeachUntilRefused(MemoryClient& client, const PointCloud& cloud,
                               std::vector<int64_t>& acknowledged) {
  for (int i = 0; i < 2000; ++i) {
    absl::StatusOr<int64_t> id = client.Teach("cup", cloud);
    if (!id.ok()) return id.status();
    acknowledged.push_back(*id);
  }
  return absl::OkStatus();
}

// A database quota stands in for a full disk (SQLite reports both alike):
// writers get RESOURCE_EXHAUSTED naming the cause, recognition goes on,
// nothing acknowledged is lost, and writes succeed again once there is room
// (instances deleted, or a larger quota after a restart).
TEST(StorageFaultsTest, FullDiskRefusesWritesAndKeepsServing) {
  TempDir dir;
  const std::string data = dir.path() + "/data";
  const PointCloud cup = SampleCloud("cup", 0);
  std::vector<int64_t> acknowledged;
  {
    ServerProcess server(data, {"--max-database-mb", "2"});
    ASSERT_TRUE(server.WaitForPort(std::chrono::seconds(10)));
    MemoryClient client(server.address(), "filler");
    ASSERT_TRUE(client.WaitUntilServing(std::chrono::seconds(10)).ok());
    const absl::Status full = TeachUntilRefused(client, cup, acknowledged);
    ASSERT_FALSE(acknowledged.empty());
    ASSERT_EQ(full.code(), absl::StatusCode::kResourceExhausted) << full;
    EXPECT_NE(full.message().find("full"), std::string::npos) << full;
    // Still full, still answering.
    EXPECT_EQ(client.Teach("cup", cup).status().code(),
              absl::StatusCode::kResourceExhausted);
    absl::StatusOr<v1::RecognizeResponse> recognized = client.Recognize(cup);
    ASSERT_TRUE(recognized.ok()) << recognized.status();
    EXPECT_EQ(recognized->label(), "cup");
    EXPECT_EQ(client.GetMemoryInfo()->instance_count(),
              static_cast<int64_t>(acknowledged.size()));
    // Deleting makes room.
    for (int i = 0; i < 5; ++i) {
      ASSERT_TRUE(client.DeleteInstance(acknowledged.back()).ok());
      acknowledged.pop_back();
    }
    absl::StatusOr<int64_t> again = client.Teach("cup", cup);
    ASSERT_TRUE(again.ok()) << again.status();
    acknowledged.push_back(*again);
    EXPECT_EQ(server.Stop(SIGTERM, std::chrono::seconds(10)), 0);
  }
  ServerProcess larger(data, {"--max-database-mb", "64"});
  ASSERT_TRUE(larger.WaitForPort(std::chrono::seconds(10)));
  MemoryClient client(larger.address(), "checker");
  ASSERT_TRUE(client.WaitUntilServing(std::chrono::seconds(10)).ok());
  EXPECT_EQ(client.GetMemoryInfo()->instance_count(),
            static_cast<int64_t>(acknowledged.size()));
  for (int64_t id : acknowledged)
    EXPECT_TRUE(client.GetInstance(id).ok()) << id;
  EXPECT_TRUE(client.Teach("cup", cup).ok());
}

// A database the server may not write, either of the two files: it refuses
// to start, names the file, says why, and exits non-zero (it never serves a
// memory that would drop what robots teach). Permissions do not bind root,
// so a root test gives the folder to nobody and runs the server as nobody.
TEST(StorageFaultsTest, ReadOnlyDatabaseIsAClearRefusal) {
  TempDir dir;
  const std::string data = dir.path() + "/data";
  TeachThenStop(data, 1);
  if (::testing::Test::HasFatalFailure()) return;
  namespace fs = std::filesystem;
  fs::permissions(dir.path(), fs::perms(0755));
  std::optional<uid_t> user;
  if (geteuid() == 0) {
    user = 65534;  // nobody
    for (const fs::directory_entry& entry : fs::directory_iterator(data)) {
      ASSERT_EQ(chown(entry.path().c_str(), *user, *user), 0) << entry.path();
    }
    ASSERT_EQ(chown(data.c_str(), *user, *user), 0);
  }
  for (const char* file : {"objmem.db", "clouds.db"}) {
    SCOPED_TRACE(file);
    fs::permissions(data + "/" + file, fs::perms(0444));
    ServerProcess server(data, {}, user);
    // Signal 0 only waits: the server has to exit by itself.
    const int exit_code = server.Stop(0, std::chrono::seconds(10));
    const std::string log = ReadTextFile(server.log_path());
    fs::permissions(data + "/" + file, fs::perms(0644));
    EXPECT_EQ(exit_code, 1) << log;
    EXPECT_NE(log.find(std::string(file) + " is read-only"), std::string::npos)
        << log;
    fs::remove(server.log_path());
  }
}

// The damages a test makes to a database file: its header, every other
// page, or its last two thirds.
struct Damage {
  std::string name;
  std::string bytes;
};
std::vector<Damage> DamagesOf(const std::string& intact) {
  std::string header = intact, pages = intact;
  header.replace(0, 100, std::string(100, '\x5a'));
  for (size_t at = 4096; at + 4096 <= pages.size(); at += 8192) {
    pages.replace(at + 16, 512, std::string(512, '\xff'));
  }
  return {{"garbage header", header},
          {"scribbled pages", pages},
          {"truncated", intact.substr(0, intact.size() / 3)}};
}

bool NamesCorruption(const std::string& text) {
  return text.find("corrupt") != std::string::npos ||
         text.find("malformed") != std::string::npos ||
         text.find("not a database") != std::string::npos;
}

// Writes `bytes` over DATA/FILE, its WAL gone.
void Overwrite(const std::string& data, const std::string& file,
               const std::string& bytes) {
  const std::string db = data + "/" + file;
  std::filesystem::remove(db + "-wal");
  std::filesystem::remove(db + "-shm");
  std::ofstream(db, std::ios::binary | std::ios::trunc) << bytes;
}

// Damaged files: never a crash, and never a damaged memory served as whole.
// objmem.db, which a start reads whole, refuses to start on each damage
// (exit code 1, naming it). clouds.db is read at a start only where the
// start looks (its header, the sweep's last pages): a damaged header is a
// start-up error; damage elsewhere may only show when a cloud is read, and
// then that read is FAILED_PRECONDITION naming it, while the server goes on
// serving (SQLite keeps no checksums: bytes scribbled inside a cloud's
// pages read back as they are).
TEST(StorageFaultsTest, CorruptDatabaseIsAClearStartupError) {
  TempDir dir;
  const std::string data = dir.path() + "/data";
  TeachThenStop(data, 20);
  if (::testing::Test::HasFatalFailure()) return;
  for (const std::string file : {"objmem.db", "clouds.db"}) {
    SCOPED_TRACE(file);
    const std::string intact = ReadTextFile(data + "/" + file);
    ASSERT_GT(intact.size(), 8192u);
    for (const Damage& damage : DamagesOf(intact)) {
      SCOPED_TRACE(damage.name);
      Overwrite(data, file, damage.bytes);
      ServerProcess server(data);
      const bool must_refuse =
          file == "objmem.db" || damage.name == "garbage header";
      // Serving, or refused: a start that ends in a refusal may listen
      // first (it loads after it listens).
      const bool serving = !must_refuse &&
                           server.WaitForPort(std::chrono::seconds(20)) &&
                           MemoryClient(server.address(), "checker")
                               .WaitUntilServing(std::chrono::seconds(30))
                               .ok();
      if (!serving) {
        const int exit_code = server.Stop(0, std::chrono::seconds(20));
        const std::string log = ReadTextFile(server.log_path());
        EXPECT_EQ(exit_code, 1) << log;
        EXPECT_TRUE(NamesCorruption(log)) << log;
      } else {
        auto stub = v1::PerceptualMemory::NewStub(grpc::CreateChannel(
            server.address(), grpc::InsecureChannelCredentials()));
        int clouds_read = 0;
        for (int64_t id = 1; id <= 20; ++id) {
          grpc::ClientContext context;
          context.AddMetadata("x-robot-id", "checker");
          v1::GetInstanceRequest request;
          request.set_instance_id(id);
          request.set_include_cloud(true);
          v1::Instance instance;
          const grpc::Status status =
              stub->GetInstance(&context, request, &instance);
          if (status.ok()) {
            ++clouds_read;
            EXPECT_EQ(instance.cloud().xyz_size(), 3 * instance.point_count())
                << id;
          } else {
            EXPECT_EQ(status.error_code(), grpc::FAILED_PRECONDITION)
                << id << ": " << status.error_message();
            EXPECT_TRUE(NamesCorruption(status.error_message()))
                << id << ": " << status.error_message();
          }
        }
        // Past the end of the file no cloud reads (a page SQLite reads
        // whole but wrong is served as it reads: it keeps no checksums).
        if (damage.name == "truncated") {
          EXPECT_LT(clouds_read, 20);
        }
        MemoryClient client(server.address(), "checker");
        EXPECT_TRUE(client.GetMemoryInfo().ok()) << "the server stopped";
        EXPECT_EQ(server.Stop(SIGTERM, std::chrono::seconds(60)), 0);
      }
      std::filesystem::remove(server.log_path());
    }
    Overwrite(data, file, intact);
  }
}

// A stored instance the memory refuses (here a shape of the wrong size, in
// the second of the start-up's batches): exit code 1 and an error naming
// the instance, never a crash or a memory served without it.
TEST(StorageFaultsTest, ADamagedInstanceIsAClearStartupError) {
  TempDir dir;
  const std::string data = dir.path() + "/data";
  TeachThenStop(data, 1100);
  if (::testing::Test::HasFatalFailure()) return;
  {
    absl::StatusOr<std::unique_ptr<storage::SqliteDatabase>> db =
        storage::SqliteDatabase::Open(data + "/objmem.db", /*create=*/false);
    ASSERT_TRUE(db.ok()) << db.status();
    ASSERT_TRUE((*db)
                    ->Execute("UPDATE instances SET shape = "
                              "x'0000803f0000803f' WHERE id = 1050")
                    .ok());
  }
  ServerProcess server(data);
  const int exit_code = server.Stop(0, std::chrono::seconds(20));
  const std::string log = ReadTextFile(server.log_path());
  EXPECT_EQ(exit_code, 1) << log;
  EXPECT_NE(log.find("damaged"), std::string::npos) << log;
  EXPECT_NE(log.find("instance 1050: view.shape has 2 values"),
            std::string::npos)
      << log;
}

}  // namespace
}  // namespace objmem
