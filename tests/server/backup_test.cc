// Issue 6 §5: `objmem backup DEST` while eight robots keep teaching; the
// copy, served by a new server, holds every instance acknowledged before
// the backup began.
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>

#include "absl/strings/str_cat.h"
#include "tests/server/server_test_support.h"
#include "tests/test_data.h"

namespace objmem {
namespace {

using client::MemoryClient;
using testing::RunCommand;
using testing::SampleCloud;
using testing::ServerProcess;
using testing::TempDir;

TEST(BackupTest, OnlineCopyHoldsEveryAcknowledgedInstance) {
  TempDir dir;
  const std::string data = dir.path() + "/data";
  const std::string copy = dir.path() + "/copy.db";
  const PointCloud sources[] = {SampleCloud("cup", 0), SampleCloud("plate", 0)};
  const char* const labels[] = {"cup", "plate"};
  std::map<int64_t, std::string> acknowledged;
  std::map<int64_t, std::string> before_backup;
  {
    ServerProcess server(data);
    ASSERT_TRUE(server.WaitForPort(std::chrono::seconds(10)));
    MemoryClient admin(server.address(), "admin");
    ASSERT_TRUE(admin.WaitUntilServing(std::chrono::seconds(10)).ok());
    std::mutex mutex;
    std::atomic<bool> stop{false};
    std::atomic<int> failures{0};
    std::vector<std::thread> robots;
    for (int r = 0; r < 8; ++r) {
      robots.emplace_back([&, r] {
        MemoryClient client(server.address(), absl::StrCat("robot-", r));
        for (int i = 0; !stop; ++i) {
          const int k = (r + i) % 2;
          absl::StatusOr<int64_t> id = client.Teach(labels[k], sources[k]);
          if (!id.ok()) {
            ++failures;
            continue;
          }
          std::lock_guard lock(mutex);
          acknowledged[*id] = labels[k];
        }
      });
    }
    // Let the storm build up, then back up in the middle of it; a server
    // that stops answering fails the test instead of hanging it.
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::seconds(60);
    bool built_up = false;
    while (!built_up && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      std::lock_guard lock(mutex);
      built_up = acknowledged.size() >= 200;
    }
    if (!built_up) {
      stop = true;
      for (std::thread& robot : robots) robot.join();
      FAIL() << "fewer than 200 teaches acknowledged within 60 s ("
             << failures.load() << " failed)";
    }
    {
      std::lock_guard lock(mutex);
      before_backup = acknowledged;
    }
    std::string out;
    EXPECT_EQ(RunCommand(absl::StrCat(OBJMEM_CLI_BINARY, " backup --server ",
                                      server.address(), " ", copy, " 2>&1"),
                         out),
              0)
        << out;
    EXPECT_NE(out.find("backed up"), std::string::npos) << out;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    stop = true;
    for (std::thread& robot : robots) robot.join();
    EXPECT_EQ(failures.load(), 0);

    // Bad destinations are refused with the reason.
    EXPECT_EQ(admin.Backup("relative/copy.db").status().code(),
              absl::StatusCode::kInvalidArgument);
    EXPECT_EQ(admin.Backup(dir.path() + "/missing/copy.db").status().code(),
              absl::StatusCode::kNotFound);
    EXPECT_EQ(admin.Backup(copy).status().code(),
              absl::StatusCode::kAlreadyExists);
    absl::StatusOr<v1::BackupResponse> live = admin.Backup(data + "/objmem.db");
    EXPECT_EQ(live.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(live.status().message().find("live database"), std::string::npos);
    EXPECT_EQ(server.Stop(SIGTERM, std::chrono::seconds(10)), 0);
  }
  EXPECT_GT(acknowledged.size(), before_backup.size());

  // Restore: the copy is a database folder's objmem.db.
  const std::string restored = dir.path() + "/restored";
  std::filesystem::create_directories(restored);
  std::filesystem::copy_file(copy, restored + "/objmem.db");
  ServerProcess server(restored);
  ASSERT_TRUE(server.WaitForPort(std::chrono::seconds(10)));
  MemoryClient client(server.address(), "checker");
  ASSERT_TRUE(client.WaitUntilServing(std::chrono::seconds(10)).ok());
  EXPECT_GE(client.GetMemoryInfo()->instance_count(),
            static_cast<int64_t>(before_backup.size()));
  for (const auto& [id, label] : before_backup) {
    absl::StatusOr<v1::Instance> found = client.GetInstance(id);
    ASSERT_TRUE(found.ok()) << "instance " << id << ": " << found.status();
    EXPECT_EQ(found->label(), label);
  }
}

}  // namespace
}  // namespace objmem
