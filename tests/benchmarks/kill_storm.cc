// Issue 23 §4, a long run (not in CI): three objmem-server replicas on a
// real PostgreSQL 15, robots teaching through each of them, and SIGKILL of a
// random replica OBJMEM_KILLS times (default 100), with PostgreSQL stopped
// -m immediate and started again OBJMEM_DATABASE_CRASHES times (default 5)
// spread among the kills. In the end every replica holds every
// acknowledged write, once (ExpectIdenticalMemories, as the CI suites
// check it after their 20 kills and one crash).
// Usage: build/tests/benchmarks/kill_storm   OBJMEM_KILLS=100
//        OBJMEM_DATABASE_CRASHES=5 OBJMEM_KILL_SEED=1
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <iostream>
#include <random>
#include <thread>

#include "tests/postgres_server.h"
#include "tests/server/replica_cluster.h"

namespace objmem::testing {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

int FromEnvironment(const char* name, int otherwise) {
  const char* value = std::getenv(name);
  return value == nullptr ? otherwise : std::atoi(value);
}

TEST(KillStorm, RandomKillsAndDatabaseCrashesLoseNoAcknowledgedWrite) {
  const int kills = FromEnvironment("OBJMEM_KILLS", 100);
  const int crashes = FromEnvironment("OBJMEM_DATABASE_CRASHES", 5);
  std::mt19937 random(FromEnvironment("OBJMEM_KILL_SEED", 1));
  OBJMEM_START_POSTGRES(postgres);
  constexpr size_t kReplicas = 3;
  Cluster cluster(*postgres);
  for (size_t i = 0; i < kReplicas; ++i) {
    ASSERT_NO_FATAL_FAILURE(cluster.Start(i));
  }
  // Two robots on each replica: a robot whose replica dies hears
  // UNAVAILABLE and teaches again once it is back. Each pauses 100 ms after
  // a teach, so the memory grows by at most 60 instances a second and a
  // restarted replica loads it within Cluster::Start's 30 s to the end
  // (closed-loop robots grew it past 100,000 in ten minutes, and a load
  // past 20 s).
  Acknowledged acked;
  std::vector<std::unique_ptr<Storm>> storms;
  for (size_t i = 0; i < kReplicas; ++i) {
    storms.push_back(std::make_unique<Storm>());
    storms.back()->pause = milliseconds(100);
    storms.back()->Start(cluster.replica(i).address(), 2, acked,
                         /*recognize_after_teach=*/false);
  }
  const auto start = std::chrono::steady_clock::now();
  std::uniform_int_distribution<size_t> victim(0, kReplicas - 1);
  std::uniform_int_distribution<int> between_ms(200, 1000);
  int crashed = 0;
  for (int kill = 1; kill <= kills; ++kill) {
    std::this_thread::sleep_for(milliseconds(between_ms(random)));
    const size_t i = victim(random);
    cluster.replica(i).Stop(SIGKILL, seconds(10));
    std::this_thread::sleep_for(milliseconds(100));
    ASSERT_NO_FATAL_FAILURE(cluster.Start(i)) << "after kill " << kill;
    // The crashes fall in the middle of equal stretches of kills.
    if (crashed < crashes &&
        kill == (2 * crashed + 1) * kills / (2 * crashes)) {
      ASSERT_TRUE(postgres->Stop("immediate"));
      std::this_thread::sleep_for(milliseconds(between_ms(random)));
      ASSERT_TRUE(postgres->Restart());
      ++crashed;
    }
  }
  std::this_thread::sleep_for(seconds(1));
  int teaches = 0, unavailable = 0;
  for (auto& storm : storms) {
    storm->Stop();
    teaches += storm->teaches;
    unavailable += storm->teach_unavailable;
  }
  const double minutes =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count() /
      60;
  std::cout << kills << " kills and " << crashed << " database crashes in "
            << minutes << " min: " << teaches << " teaches acknowledged, "
            << unavailable << " refused UNAVAILABLE (and retried)" << std::endl;
  EXPECT_EQ(crashed, crashes);
  EXPECT_GT(teaches, 0);
  ExpectIdenticalMemories(cluster, acked, unavailable);
  std::cout << "every replica holds all " << acked.labels.size()
            << " acknowledged instances, the database as many as each"
            << std::endl;
}

}  // namespace
}  // namespace objmem::testing
