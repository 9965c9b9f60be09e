// Issue 6 §3: a teach storm from 8 robots, the server killed with SIGKILL at
// random moments, 20 times over one database. After each kill the file
// passes SQLite's integrity check; after each restart every acknowledged
// Teach is there, unchanged, and every stored instance is whole.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>

#include <atomic>
#include <iostream>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <thread>

#include "absl/strings/str_cat.h"
#include "tests/server/server_test_support.h"

namespace objmem {
namespace {

using client::MemoryClient;
using testing::SampleCloud;
using testing::ServerProcess;
using testing::TempDir;

constexpr int kRounds = 20;
constexpr int kRobots = 8;
const char* const kCategories[] = {"cup", "plate"};

struct Taught {
  std::string label;
  std::string robot;
  int source;  // which sample cloud
};

// The rows of `sql` on the SQLite file `path` (read-only, beside the
// server), joined, their columns by '|'; with `attached`, that file is
// schema c.
std::string Query(const std::string& path, const char* sql,
                  const std::string& attached = "") {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) !=
      SQLITE_OK) {
    sqlite3_close(db);
    return "cannot open";
  }
  if (!attached.empty() &&
      sqlite3_exec(db, ("ATTACH '" + attached + "' AS c").c_str(), nullptr,
                   nullptr, nullptr) != SQLITE_OK) {
    sqlite3_close(db);
    return "cannot attach";
  }
  std::string result;
  sqlite3_stmt* statement = nullptr;
  if (sqlite3_prepare_v2(db, sql, -1, &statement, nullptr) != SQLITE_OK) {
    result = sqlite3_errmsg(db);
  }
  while (statement != nullptr && sqlite3_step(statement) == SQLITE_ROW) {
    for (int c = 0; c < sqlite3_column_count(statement); ++c) {
      if (c > 0) result += '|';
      result +=
          reinterpret_cast<const char*>(sqlite3_column_text(statement, c));
    }
  }
  sqlite3_finalize(statement);
  sqlite3_close(db);
  return result;
}

TEST(CrashStormTest, AcknowledgedTeachesSurviveTwentyKills) {
  TempDir dir;
  const std::string data = dir.path() + "/data";
  std::vector<PointCloud> sources;
  for (const char* category : kCategories) {
    for (int i = 0; i < 2; ++i) sources.push_back(SampleCloud(category, i));
  }
  std::map<int64_t, Taught> acknowledged;      // over every round
  std::map<int, std::string> shape_of_source;  // serialized, from round 1 on
  std::mt19937 rng(2026);
  // The kill lands after a random number of acknowledged teaches, with
  // eight robots' calls in flight: a random moment of the storm that does
  // not depend on how fast this machine is (a delay in milliseconds let a
  // fast machine teach thousands a round, and every round checks all
  // before it).
  std::uniform_int_distribution<int> kill_after_teaches(20, 200);

  for (int round = 0; round < kRounds; ++round) {
    SCOPED_TRACE(absl::StrCat("round ", round));
    ServerProcess server(data);
    ASSERT_TRUE(server.WaitForPort(std::chrono::seconds(20)));
    {
      MemoryClient checker(server.address(), "checker");
      ASSERT_TRUE(checker.WaitUntilServing(std::chrono::seconds(20)).ok());
      // Everything acknowledged before is here and unchanged.
      for (const auto& [id, taught] : acknowledged) {
        absl::StatusOr<v1::Instance> found = checker.GetInstance(id);
        ASSERT_TRUE(found.ok())
            << "acknowledged instance " << id << " lost: " << found.status();
        EXPECT_EQ(found->label(), taught.label) << id;
        EXPECT_EQ(found->robot_id(), taught.robot) << id;
        EXPECT_EQ(found->point_count(),
                  static_cast<int64_t>(sources[taught.source].size()))
            << id;
        std::string shape(reinterpret_cast<const char*>(found->shape().data()),
                          found->shape_size() * sizeof(float));
        auto [known, first] = shape_of_source.try_emplace(taught.source, shape);
        EXPECT_TRUE(first || known->second == shape)
            << "instance " << id << " changed across kill -9";
      }
      // Every stored instance, acknowledged or not, is whole.
      v1::ListInstancesRequest request;
      request.set_page_size(1000);
      int64_t stored = 0;
      do {
        absl::StatusOr<v1::ListInstancesResponse> page =
            checker.ListInstances(request);
        ASSERT_TRUE(page.ok()) << page.status();
        for (const v1::Instance& instance : page->instances()) {
          ++stored;
          EXPECT_TRUE(instance.label() == "cup" || instance.label() == "plate")
              << instance.instance_id();
          EXPECT_GE(instance.point_count(), 10) << instance.instance_id();
        }
        request.set_page_token(page->next_page_token());
      } while (!request.page_token().empty());
      EXPECT_GE(stored, static_cast<int64_t>(acknowledged.size()));
      // Each instance has its cloud in the other file, and no cloud is
      // left without its instance (a kill between the two files' commits
      // leaves such orphans; the start swept them).
      EXPECT_EQ(Query(data + "/objmem.db",
                      "SELECT (SELECT COUNT(*) FROM instances i LEFT JOIN "
                      "c.clouds k ON k.id = i.id WHERE k.id IS NULL OR "
                      "length(k.cloud_xyz) <> 12 * i.point_count), "
                      "(SELECT COUNT(*) FROM c.clouds k LEFT JOIN instances "
                      "i ON i.id = k.id WHERE i.id IS NULL)",
                      data + "/clouds.db"),
                "0|0");
    }

    // The storm: eight robots teaching until the server dies under them.
    std::mutex mutex;
    std::vector<std::thread> robots;
    std::atomic<int> teaches{0};
    for (int r = 0; r < kRobots; ++r) {
      robots.emplace_back([&, r] {
        const std::string robot = absl::StrCat("storm-", r);
        MemoryClient client(server.address(), robot, std::chrono::seconds(5));
        for (int i = 0;; ++i) {
          const int source = (r + i) % static_cast<int>(sources.size());
          const std::string label = kCategories[source / 2];
          absl::StatusOr<int64_t> id = client.Teach(label, sources[source]);
          if (!id.ok()) return;  // the server is gone
          ++teaches;
          std::lock_guard lock(mutex);
          acknowledged[*id] = {label, robot, source};
        }
      });
    }
    // Mid-storm: once this round's count of teaches is acknowledged (the
    // deadline only ends a storm that never gets going).
    const int kill_at = kill_after_teaches(rng);
    const auto give_up =
        std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (teaches.load() < kill_at &&
           std::chrono::steady_clock::now() < give_up) {
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    EXPECT_EQ(server.Stop(SIGKILL, std::chrono::seconds(10)), 128 + SIGKILL);
    for (std::thread& robot : robots) robot.join();
    EXPECT_GT(teaches.load(), 0) << "the storm never reached the server";
    for (const char* file : {"/objmem.db", "/clouds.db"}) {
      EXPECT_EQ(Query(data + file, "PRAGMA integrity_check"), "ok") << file;
    }
  }
  EXPECT_GT(acknowledged.size(), static_cast<size_t>(kRounds));
  std::cout << acknowledged.size() << " acknowledged teaches over " << kRounds
            << " kills, all present and unchanged\n";
}

}  // namespace
}  // namespace objmem
