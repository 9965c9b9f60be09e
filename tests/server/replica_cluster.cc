#include "tests/server/replica_cluster.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "client/memory_client.h"

namespace objmem::testing {

using client::MemoryClient;
using std::chrono::milliseconds;
using std::chrono::seconds;
using Clock = std::chrono::steady_clock;

namespace {

double MillisSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start)
      .count();
}

}  // namespace

PointCloud DistinctView(int seed) {
  static const std::vector<PointCloud> samples = {
      SampleCloud("cup", 0), SampleCloud("fork", 0), SampleCloud("plate", 0),
      SampleCloud("pepsi", 0)};
  const PointCloud& sample = samples[seed % samples.size()];
  PointCloud view;
  const size_t step = 5 + seed % 97;
  for (size_t i = 0; i < sample.size(); ++i) {
    if ((i + seed / 4) % step == 0) continue;
    view.xyz.insert(view.xyz.end(), sample.xyz.begin() + 3 * i,
                    sample.xyz.begin() + 3 * i + 3);
    view.rgb.insert(view.rgb.end(), sample.rgb.begin() + 3 * i,
                    sample.rgb.begin() + 3 * i + 3);
  }
  return view;
}

double Quantile(std::vector<double>& values, double q) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const size_t at = static_cast<size_t>(
      std::ceil(q * static_cast<double>(values.size())) - 1);
  return values[std::min(values.size() - 1, at)];
}

Cluster::Cluster(PostgresServer& postgres, std::vector<std::string> flags,
                 const std::string& database, bool through_proxies)
    : postgres_(postgres),
      database_(database),
      uri_(postgres.Uri(database)),
      flags_(std::move(flags)),
      through_proxies_(through_proxies) {}

std::string Cluster::uri(size_t i) const {
  return through_proxies_ ? postgres_.UriThrough(proxies_[i]->port(), database_)
                          : uri_;
}

std::string Cluster::display(size_t i) const {
  const int port = through_proxies_ ? proxies_[i]->port() : postgres_.port();
  return absl::StrCat("postgresql://objmem@127.0.0.1:", port, "/", database_);
}

void Cluster::Start(size_t i) {
  if (replicas_.size() <= i) replicas_.resize(i + 1);
  if (through_proxies_ && proxies_.size() <= i) {
    proxies_.resize(i + 1);
    std::string error;
    proxies_[i] = FaultProxy::Start(postgres_.port(), error);
    ASSERT_NE(proxies_[i], nullptr) << error;
  }
  std::vector<std::string> flags = {"--database", uri(i)};
  if (replicas_[i] != nullptr) {
    flags.insert(flags.end(), {"--listen", replicas_[i]->address()});
  }
  flags.insert(flags.end(), flags_.begin(), flags_.end());
  replicas_[i] = std::make_unique<ServerProcess>(
      dir_.path() + "/replica" + std::to_string(i), flags);
  ASSERT_TRUE(replicas_[i]->WaitForPort(seconds(30)))
      << ReadTextFile(replicas_[i]->log_path());
  MemoryClient probe(replicas_[i]->address(), "probe");
  ASSERT_TRUE(probe.WaitUntilServing(seconds(30)).ok())
      << ReadTextFile(replicas_[i]->log_path());
}

std::string Cluster::Target() const {
  std::vector<std::string> addresses;
  for (const auto& replica : replicas_) {
    addresses.push_back(replica->address());
  }
  return "ipv4:" + absl::StrJoin(addresses, ",");
}

bool Eventually(const std::function<bool()>& reached,
                std::chrono::milliseconds deadline) {
  const auto give_up = std::chrono::steady_clock::now() + deadline;
  while (!reached()) {
    if (std::chrono::steady_clock::now() > give_up) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

void Acknowledged::Add(int64_t id, const std::string& label, int64_t at) {
  std::lock_guard lock(mutex);
  labels[id] = label;
  version = std::max(version, at);
}

void Storm::Start(const std::string& target, int robot_count,
                  Acknowledged& acked, bool recognize_after_teach) {
  // Robots of every storm of the test teach views of their own.
  static std::atomic<int> robots_started{0};
  for (int r = 0; r < robot_count; ++r) {
    robots.emplace_back([&, target, recognize_after_teach,
                         robot = robots_started++] {
      MemoryClient client(target, "robot-" + std::to_string(robot), deadline);
      for (int i = 0; !stop; ++i) {
        const std::string label = absl::StrCat("r", robot, "-c", i % 4);
        const PointCloud view = DistinctView(robot * 100'000 + i);
        const Clock::time_point start = Clock::now();
        absl::StatusOr<int64_t> id = client.Teach(label, view);
        {
          std::lock_guard lock(mutex);
          teach_ms.push_back(MillisSince(start));
          if (absl::IsUnavailable(id.status())) {
            if (unavailable.empty()) first_unavailable = Clock::now();
            if (unavailable.size() < 20) {
              unavailable.emplace_back(id.status().message());
            }
          }
        }
        if (!id.ok()) {
          (absl::IsUnavailable(id.status()) ? teach_unavailable
                                            : teach_other)++;
          if (!absl::IsUnavailable(id.status())) {
            ADD_FAILURE() << "Teach: " << id.status();
          }
          std::this_thread::sleep_for(milliseconds(20));
          continue;
        }
        ++teaches;
        acked.Add(*id, label, client.memory_version());
        std::this_thread::sleep_for(pause);
        if (!recognize_after_teach) continue;
        absl::StatusOr<v1::RecognizeResponse> seen =
            client.Recognize(view, /*top_k=*/20);
        ++recognitions;
        if (!seen.ok()) {
          ++recognition_failures;
          ADD_FAILURE() << "Recognize: " << seen.status();
          continue;
        }
        bool found = false;
        for (const v1::Neighbour& n : seen->neighbours()) {
          found = found || (n.instance_id() == *id && n.distance() == 0);
        }
        // Views of a long storm repeat: when the nearest twenty are all
        // identical to it, it is asked for by id (the same replica, the
        // same version).
        const bool tied = seen->neighbours_size() == 20 &&
                          seen->neighbours(19).distance() == 0;
        if (!found && tied) found = client.GetInstance(*id).ok();
        if (!found) ++not_found;
      }
    });
  }
}

void Storm::Stop() {
  stop = true;
  for (std::thread& robot : robots) robot.join();
  robots.clear();
}

double Storm::LongestTeachMs() {
  std::lock_guard lock(mutex);
  return teach_ms.empty() ? 0
                          : *std::max_element(teach_ms.begin(), teach_ms.end());
}

double Storm::TeachQuantileMs(double q) {
  std::lock_guard lock(mutex);
  return Quantile(teach_ms, q);
}

void Watchers::Start(const std::string& target, int count,
                     const std::vector<PointCloud>& views) {
  for (int w = 0; w < count; ++w) {
    threads.emplace_back([&, target, w, views] {
      MemoryClient watcher(target, "watcher-" + std::to_string(w), seconds(10));
      for (int i = 0; !stop; ++i) {
        const Clock::time_point start = Clock::now();
        absl::StatusOr<v1::RecognizeResponse> seen =
            watcher.Recognize(views[(w + i) % views.size()]);
        {
          std::lock_guard lock(mutex);
          recognize_ms.push_back(MillisSince(start));
        }
        ++watched;
        if (!seen.ok()) {
          ++failures;
          ADD_FAILURE() << "Recognize: " << seen.status();
        }
      }
    });
  }
}

void Watchers::Stop() {
  stop = true;
  for (std::thread& thread : threads) thread.join();
  threads.clear();
}

double Watchers::QuantileMs(double q) {
  std::lock_guard lock(mutex);
  return Quantile(recognize_ms, q);
}

void ExpectIdenticalMemories(Cluster& cluster, Acknowledged& acked,
                             int unacknowledged) {
  std::vector<std::map<int64_t, v1::Instance>> memories(cluster.size());
  int64_t version = 0, count = 0;
  for (size_t r = 0; r < cluster.size(); ++r) {
    MemoryClient replica(cluster.replica(r).address(), "checker", seconds(10));
    replica.SawMemoryVersion(acked.version);
    absl::StatusOr<v1::GetMemoryInfoResponse> info = replica.GetMemoryInfo();
    ASSERT_TRUE(info.ok()) << info.status();
    // Catch up to the acknowledged version first.
    ASSERT_TRUE(replica.ListCategories().ok());
    info = replica.GetMemoryInfo();
    ASSERT_TRUE(info.ok());
    if (r == 0) version = info->memory_version();
    if (r == 0) count = info->instance_count();
    EXPECT_EQ(info->memory_version(), version) << "replica " << r;
    EXPECT_EQ(info->instance_count(), count) << "replica " << r;
    EXPECT_GE(info->instance_count(),
              static_cast<int64_t>(acked.labels.size()));
    EXPECT_LE(info->instance_count(),
              static_cast<int64_t>(acked.labels.size()) + unacknowledged);
    for (const auto& [id, label] : acked.labels) {
      absl::StatusOr<v1::Instance> instance = replica.GetInstance(id);
      ASSERT_TRUE(instance.ok())
          << "replica " << r << " lacks acknowledged instance " << id << ": "
          << instance.status();
      EXPECT_EQ(instance->label(), label);
      memories[r][id] = *instance;
    }
  }
  // The database holds what every replica holds, once.
  std::string stored = cluster.postgres().Psql(
      cluster.database(), "SELECT COUNT(*) FROM instances");
  while (!stored.empty() && stored.back() == '\n') stored.pop_back();
  EXPECT_EQ(stored, std::to_string(count)) << "instances in the database";
  for (size_t r = 1; r < cluster.size(); ++r) {
    for (const auto& [id, instance] : memories[0]) {
      const v1::Instance& other = memories[r][id];
      EXPECT_EQ(other.robot_id(), instance.robot_id());
      EXPECT_EQ(other.created_unix_micros(), instance.created_unix_micros());
      EXPECT_EQ(other.event(), instance.event());
      ASSERT_EQ(other.shape_size(), instance.shape_size());
      EXPECT_EQ(0, std::memcmp(other.shape().data(), instance.shape().data(),
                               sizeof(float) * instance.shape_size()))
          << "instance " << id << " differs on replica " << r;
    }
  }
}

}  // namespace objmem::testing
