// Issue 23 §3: the faults of a real network between a replica and its
// database, which kill -9 cannot make. Three objmem-server replicas (the real
// binary) reach a real PostgreSQL 15 each through a FaultProxy of its own;
// robots storm them; one replica's link is partitioned, stalled (half-open),
// slowed or made to flap. Its recognitions go on from RAM, its writes fail
// Unavailable naming the database within their deadline, the other replicas
// do not notice, and in the end every acknowledged write is on every
// replica, once.
#include <gtest/gtest.h>

#include <chrono>
#include <iostream>
#include <random>
#include <thread>

#include "absl/strings/str_cat.h"
#include "client/memory_client.h"
#include "tests/postgres_server.h"
#include "tests/server/replica_cluster.h"

namespace objmem::testing {
namespace {

using client::MemoryClient;
using std::chrono::milliseconds;
using std::chrono::seconds;
using Clock = std::chrono::steady_clock;

// The replicas give a silent database this long (--connect-timeout); the
// robots' calls have two and a half times as long.
constexpr seconds kConnectTimeout{4};
constexpr seconds kDeadline{10};
constexpr size_t kFaulty = 2;

class NetworkFaultTest : public ::testing::Test {
 protected:
  void SetUp() override {
    OBJMEM_START_POSTGRES(started);
    postgres_ = std::move(started);
    cluster_ = std::make_unique<Cluster>(
        *postgres_,
        // A CI disk's fsync may stall every replica's commits for a second:
        // the robots' reads wait longer for their writes than by default,
        // which is not what these tests measure.
        std::vector<std::string>{"--connect-timeout",
                                 std::to_string(kConnectTimeout.count()),
                                 "--max-catch-up-ms", "5000"},
        "objmem", /*through_proxies=*/true);
    for (size_t i = 0; i < 3; ++i) ASSERT_NO_FATAL_FAILURE(cluster_->Start(i));
    // Views the faulty replica's watchers recognize, taught before.
    MemoryClient teacher(cluster_->replica(kFaulty).address(), "teacher",
                         kDeadline);
    for (int i = 0; i < 4; ++i) {
      known_.push_back(DistinctView(900'000 + i));
      absl::StatusOr<int64_t> id =
          teacher.Teach(absl::StrCat("known-", i), known_.back());
      ASSERT_TRUE(id.ok()) << id.status();
      acked_.Add(*id, absl::StrCat("known-", i), teacher.memory_version());
    }
  }

  // Eight robots: six teach and recognize on the two healthy replicas, two
  // teach on the faulty one; two more recognize there what was known
  // before.
  void StartStorms() {
    storm_.deadline = faulty_.deadline = kDeadline;
    // A storm, not a flood: each robot teaches some 20 times a second.
    storm_.pause = faulty_.pause = milliseconds(40);
    storm_.Start("ipv4:" + cluster_->replica(0).address() + "," +
                     cluster_->replica(1).address(),
                 6, acked_);
    faulty_.Start(cluster_->replica(kFaulty).address(), 2, acked_,
                  /*recognize_after_teach=*/false);
    watchers_.Start(cluster_->replica(kFaulty).address(), 2, known_);
  }

  // StartStorms, then waits until every side has made progress, so that a
  // fault lands in the middle of writes and reads.
  void StartStormsAndWaitForThem() {
    StartStorms();
    ASSERT_TRUE(Eventually([&] {
      return storm_.teaches >= 20 && faulty_.teaches >= 5 &&
             watchers_.watched >= 5;
    })) << "the storms did not get going";
  }

  // Stops the robots once the faulty replica takes writes again, and
  // checks what every fault must leave: the healthy replicas never failed,
  // the faulty one refused writes only Unavailable, naming its database,
  // within the deadline, and never failed a read; every replica holds
  // every acknowledged write, once.
  void StopAndCheck() {
    MemoryClient after(cluster_->replica(kFaulty).address(), "after",
                       kDeadline);
    absl::StatusOr<int64_t> healed;
    const Clock::time_point give_up = Clock::now() + seconds(30);
    do {
      healed = after.Teach("after", DistinctView(990'000));
    } while (!healed.ok() && Clock::now() < give_up);
    ASSERT_TRUE(healed.ok())
        << "the faulty replica never healed: " << healed.status();
    acked_.Add(*healed, "after", after.memory_version());
    // Writes go on everywhere after the fault.
    const int healthy = storm_.teaches, faulty = faulty_.teaches;
    ASSERT_TRUE(Eventually([&] {
      return storm_.teaches >= healthy + 5 && faulty_.teaches > faulty;
    })) << "writes did not go on after the fault";
    storm_.Stop();
    faulty_.Stop();
    watchers_.Stop();

    EXPECT_EQ(storm_.teach_unavailable + storm_.teach_other, 0)
        << "a healthy replica refused writes";
    EXPECT_EQ(storm_.recognition_failures, 0);
    EXPECT_EQ(storm_.not_found, 0) << "of " << storm_.recognitions;
    EXPECT_EQ(faulty_.teach_other, 0) << "not Unavailable";
    EXPECT_LT(faulty_.LongestTeachMs(), 1000.0 * kDeadline.count())
        << "a write hung to its deadline";
    for (const std::string& message : faulty_.unavailable) {
      EXPECT_NE(message.find(cluster_->display(kFaulty)), std::string::npos)
          << message;
    }
    EXPECT_EQ(watchers_.failures, 0);
    ExpectIdenticalMemories(*cluster_, acked_, faulty_.teach_unavailable);
  }

  // Milliseconds from `start` to the faulty replica's first refusal.
  double FirstRefusalAfterMs(Clock::time_point start) {
    std::lock_guard lock(faulty_.mutex);
    if (faulty_.unavailable.empty()) return -1;
    return std::chrono::duration<double, std::milli>(faulty_.first_unavailable -
                                                     start)
        .count();
  }

  std::unique_ptr<PostgresServer> postgres_;
  std::unique_ptr<Cluster> cluster_;
  std::vector<PointCloud> known_;
  Acknowledged acked_;
  Storm storm_, faulty_;
  Watchers watchers_;
};

// 1. A partition: the faulty replica's connections are reset and new ones
// refused for 10 s.
TEST_F(NetworkFaultTest, APartitionedReplicaReadsFromRamAndCatchesUp) {
  ASSERT_NO_FATAL_FAILURE(StartStormsAndWaitForThem());
  const Clock::time_point cut = Clock::now();
  const int read_before = watchers_.watched;
  cluster_->proxy(kFaulty).Cut();
  std::this_thread::sleep_for(seconds(10));  // the partition's length
  const int refused = faulty_.teach_unavailable;
  cluster_->proxy(kFaulty).Pass();
  EXPECT_GT(refused, 0) << "writes went on through a partition";
  EXPECT_GT(watchers_.watched, read_before) << "reads from RAM stopped";
  const double first = FirstRefusalAfterMs(cut);
  EXPECT_GE(first, 0);
  EXPECT_LT(first, 2000) << "a reset connection is noticed at once";
  ASSERT_NO_FATAL_FAILURE(StopAndCheck());
  EXPECT_GT(cluster_->proxy(kFaulty).resets(), 0);
}

// 2. A stall: the link stops forwarding, its connections stay open (the
// proxy's kernel acknowledges what is sent), for 10 s. The replica gives a
// silent database --connect-timeout, not TCP's hours.
TEST_F(NetworkFaultTest, AStalledLinkIsNoticedWithinTheConnectTimeout) {
  ASSERT_NO_FATAL_FAILURE(StartStormsAndWaitForThem());
  const Clock::time_point stalled = Clock::now();
  const int read_before = watchers_.watched;
  cluster_->proxy(kFaulty).Stall();
  std::this_thread::sleep_for(seconds(10));  // the stall's length
  const int refused = faulty_.teach_unavailable;
  cluster_->proxy(kFaulty).Pass();
  EXPECT_GT(refused, 0) << "writes went on through a stall";
  EXPECT_GT(watchers_.watched, read_before) << "reads from RAM stopped";
  const double first = FirstRefusalAfterMs(stalled);
  EXPECT_GE(first, 0);
  // The round trip in flight waits one connect timeout; when it was a
  // catch-up, the first teach after it waits another to reconnect.
  EXPECT_LT(first, 2000.0 * kConnectTimeout.count() + 1500)
      << "the stall was noticed late";
  ASSERT_NO_FATAL_FAILURE(StopAndCheck());
}

// 3. A slow database: 50 ms more on every round trip of every replica.
// A teach is committed in one round trip (which also reads what the log
// gained meanwhile), and concurrent teaches share a commit. So the writing
// replica's round trips to the database (counted by its proxy, not timed)
// are at most about one per teach, and the delay costs a teach no more round
// trips than without it. Recognitions never touch the database. The
// latencies are printed for the record; the figures belong to BENCHMARKS.md
// (p50, p90 and p99 from a quiet machine), not to a test on shared cores.
TEST_F(NetworkFaultTest, ASlowDatabaseAddsNoRoundTripToATeach) {
  constexpr milliseconds kRoundTrip{50};
  // One replica takes the writes, the others follow and serve reads.
  // Each window's round trips between the writing replica and the
  // database.
  long trips[3] = {0, 0, 0};
  int window = 0;
  const auto measure = [&](Storm& storm, Watchers& watchers) {
    const long before = cluster_->proxy(0).round_trips();
    storm.deadline = kDeadline;
    storm.Start(cluster_->replica(0).address(), 2, acked_,
                /*recognize_after_teach=*/false);
    watchers.Start(cluster_->replica(1).address(), 2, known_);
    // A window is a count of teaches, not a time: each compares trips to
    // teaches, and the slow one still has reads to answer.
    ASSERT_TRUE(Eventually([&] {
      return storm.teaches >= 100 && watchers.watched >= 10;
    })) << "window "
        << window << " did not get its teaches";
    storm.Stop();
    watchers.Stop();
    trips[window++] = cluster_->proxy(0).round_trips() - before;
  };
  Storm fast, slow, fast_again;
  Watchers fast_reads, slow_reads, fast_reads_again;
  measure(fast, fast_reads);
  for (size_t i = 0; i < 3; ++i) cluster_->proxy(i).Delay(kRoundTrip);
  measure(slow, slow_reads);
  for (size_t i = 0; i < 3; ++i) cluster_->proxy(i).Delay(milliseconds(0));
  measure(fast_again, fast_reads_again);
  const auto worse = [](Storm& a, Storm& b, double q) {
    return std::max(a.TeachQuantileMs(q), b.TeachQuantileMs(q));
  };
  const double fast_read_p99 =
      std::max(fast_reads.QuantileMs(0.99), fast_reads_again.QuantileMs(0.99));
  const double slow_read_p99 = slow_reads.QuantileMs(0.99);
  std::cout << "teach p50/p90/p99 ms: " << worse(fast, fast_again, 0.5) << "/"
            << worse(fast, fast_again, 0.9) << "/"
            << worse(fast, fast_again, 0.99) << " without delay, "
            << slow.TeachQuantileMs(0.5) << "/" << slow.TeachQuantileMs(0.9)
            << "/" << slow.TeachQuantileMs(0.99) << " with "
            << kRoundTrip.count() << " ms per round trip (" << slow.teaches
            << " teaches); recognize p99 ms: " << fast_read_p99 << " without, "
            << slow_read_p99 << " with; round trips " << trips[0] << ", "
            << trips[1] << ", " << trips[2] << " for " << fast.teaches << ", "
            << slow.teaches << ", " << fast_again.teaches << " teaches\n";
  EXPECT_EQ(fast.teach_unavailable + slow.teach_unavailable +
                fast_again.teach_unavailable,
            0);
  // One round trip per commit, and a commit per teach at most (the log
  // follower's wake-ups and catch-ups add a few): counted, not timed. A
  // delay changes how many teaches share a commit, never the trips a teach
  // takes.
  for (int w = 0; w < 3; ++w) {
    const Storm& storm = w == 0 ? fast : w == 1 ? slow : fast_again;
    EXPECT_GT(trips[w], 0) << "window " << w;
    // Two trips a commit would be about twice the teaches (measured here:
    // 2,624, 115 and 2,407 trips for 2,659, 115 and 2,478 teaches).
    EXPECT_LE(trips[w], storm.teaches.load() * 11 / 10 + 20)
        << "window " << w << ": more than one round trip per teach";
  }
  // The delay is real: the slow window's teaches wait for it.
  EXPECT_GE(slow.TeachQuantileMs(0.5), 0.8 * kRoundTrip.count());
  // Reads never wait on the database: the slow window answered them all.
  EXPECT_GT(slow_reads.watched.load(), 0);
  EXPECT_EQ(slow_reads.failures.load(), 0);
  ExpectIdenticalMemories(*cluster_, acked_,
                          fast.teach_unavailable + slow.teach_unavailable +
                              fast_again.teach_unavailable);
}

// 4. Flapping: the faulty replica's connections are cut every 0.25 to 1 s
// for 30 s (as many cuts as every 0.5 to 2 s for a minute, in half the
// CI's time). Nothing acknowledged is lost, nothing applied twice.
TEST_F(NetworkFaultTest, AFlappingLinkLosesAndDoublesNothing) {
  StartStorms();
  std::mt19937 random(23);
  std::uniform_int_distribution<int> pause_ms(250, 1000);
  const Clock::time_point end = Clock::now() + seconds(30);
  int cuts = 0, between_with_writes = 0;
  while (Clock::now() < end) {
    const int before = faulty_.teaches;
    std::this_thread::sleep_for(milliseconds(pause_ms(random)));
    between_with_writes += faulty_.teaches > before;
    cluster_->proxy(kFaulty).Cut();
    cluster_->proxy(kFaulty).Pass();
    ++cuts;
  }
  EXPECT_GE(cuts, 30);
  // Between cuts the faulty replica takes writes again: a cut is noticed
  // and healed, not carried to the next.
  EXPECT_GT(between_with_writes, 0) << "the faulty replica took no writes";
  ASSERT_NO_FATAL_FAILURE(StopAndCheck());
}

}  // namespace
}  // namespace objmem::testing
