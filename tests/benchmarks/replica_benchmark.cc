// Replicas sharing one PostgreSQL, measured: how soon an acknowledged Teach
// is visible on another replica (quiet, and beside a teaching storm), and
// how fast a replica holding N instances starts serving, with its RSS.
//
//   build/tests/benchmarks/replica_benchmark [SAMPLES] [INSTANCES]
//
// Starts its own PostgreSQL 15 and replicas on loopback (as the tests do)
// and prints one line per figure.
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <thread>

#include "absl/strings/str_cat.h"
#include "client/memory_client.h"
#include "recognition/recognition_options.h"
#include "storage/storage.h"
#include "tests/postgres_server.h"
#include "tests/server/server_test_support.h"

namespace objmem::testing {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;
using std::chrono::steady_clock;

double Percentile(std::vector<double> values, double p) {
  std::sort(values.begin(), values.end());
  return values[static_cast<size_t>(p * (values.size() - 1))];
}

std::unique_ptr<ServerProcess> StartReplica(const std::string& name,
                                            const std::string& uri) {
  auto replica = std::make_unique<ServerProcess>(
      name, std::vector<std::string>{"--database", uri});
  if (!replica->WaitForPort(seconds(60)) ||
      !client::MemoryClient(replica->address(), "probe")
           .WaitUntilServing(seconds(120))
           .ok()) {
    std::cerr << "replica did not start: " << ReadTextFile(replica->log_path());
    std::exit(1);
  }
  return replica;
}

int64_t RssKiB(int port) {
  // The replica listening on `port`: found through /proc.
  std::string output;
  RunCommand("ss -ltnpH 'sport = :" + std::to_string(port) +
                 "' | sed -n 's/.*pid=\\([0-9]*\\).*/\\1/p' | head -1",
             output);
  std::ifstream status("/proc/" + std::to_string(std::atoi(output.c_str())) +
                       "/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::atoll(line.c_str() + 6);
  }
  return 0;
}

void Propagation(const std::string& uri, const TempDir& dir, int samples) {
  auto writer_replica = StartReplica(dir.path() + "/a", uri);
  auto reader_replica = StartReplica(dir.path() + "/b", uri);
  const PointCloud view = SampleCloud("cup", 0);
  for (bool storm : {false, true}) {
    std::atomic<bool> stop{false};
    std::vector<std::thread> robots;
    if (storm) {
      // 8 robots teaching through both replicas meanwhile.
      for (int r = 0; r < 8; ++r) {
        robots.emplace_back([&, r] {
          client::MemoryClient robot("ipv4:" + writer_replica->address() + "," +
                                         reader_replica->address(),
                                     "storm-" + std::to_string(r));
          const PointCloud fork = SampleCloud("fork", r % 2);
          while (!stop) robot.Teach("fork", fork).IgnoreError();
        });
      }
      std::this_thread::sleep_for(seconds(1));
    }
    client::MemoryClient writer(writer_replica->address(), "writer");
    client::MemoryClient reader(reader_replica->address(), "reader");
    std::vector<double> millis;
    for (int i = 0; i < samples; ++i) {
      absl::StatusOr<int64_t> id = writer.Teach("cup", view);
      const auto acknowledged = steady_clock::now();
      if (!id.ok()) continue;
      // Answered as soon as the reader's replica has applied the teach.
      reader.SawMemoryVersion(writer.memory_version());
      if (!reader.GetInstance(*id).ok()) continue;
      millis.push_back(std::chrono::duration<double, std::milli>(
                           steady_clock::now() - acknowledged)
                           .count());
    }
    stop = true;
    for (std::thread& robot : robots) robot.join();
    std::printf(
        "propagation %s: %zu samples, p50 %.2f ms, p99 %.2f ms, max %.2f ms "
        "(Teach acknowledged on one replica -> GetInstance answered on "
        "another)\n",
        storm ? "beside 8 teaching robots" : "quiet", millis.size(),
        Percentile(millis, 0.5), Percentile(millis, 0.99),
        Percentile(millis, 1.0));
  }
}

void StartUp(const std::string& uri, const TempDir& dir, int instances) {
  {
    storage::StorageLocation location;
    location.database = uri;
    absl::StatusOr<storage::Storage> storage = storage::OpenStorage(location);
    if (!storage.ok()) {
      std::cerr << storage.status() << "\n";
      std::exit(1);
    }
    // The service's default configuration.
    const RecognitionOptions options = ServiceDefaultRecognitionOptions();
    const int size = ShapeDescriptorSize(options.shape);
    // A colour histogram of the default's size, all in one cell (stored
    // views that lacked it were refused at load as damaged).
    std::vector<float> color(ColorDescriptorSize(options.color), 0.0f);
    if (!color.empty()) color[0] = 1;
    storage->memory->SetConfiguration(DescribeRecognitionOptions(options))
        .IgnoreError();
    const PointCloud cloud = SampleCloud("cup", 0);
    std::vector<Instance> batch(1000);
    for (int done = 0; done < instances; done += 1000) {
      std::vector<storage::Insertion> insertions;
      for (size_t i = 0; i < batch.size(); ++i) {
        batch[i].label = absl::StrCat("c", (done + i) % 20);
        batch[i].view.shape.assign(size, 1.0f / size);
        batch[i].view.shape[(done + i) % size] += 0.5f;
        batch[i].view.color = color;
        insertions.push_back({&batch[i], &cloud});
      }
      if (!storage->memory->CommitInserts(insertions).ok()) std::exit(1);
    }
  }
  for (int round = 0; round < 3; ++round) {
    const auto start = steady_clock::now();
    auto replica =
        StartReplica(dir.path() + "/start" + std::to_string(round), uri);
    const double seconds_to_serve =
        std::chrono::duration<double>(steady_clock::now() - start).count();
    const std::string log = ReadTextFile(replica->log_path());
    const size_t serving = log.find("serving:");
    std::printf(
        "start-up with %d instances, round %d: SERVING %.2f s after exec, "
        "RSS %.0f MiB; log: %s",
        instances, round, seconds_to_serve,
        RssKiB(std::atoi(replica->address().substr(10).c_str())) / 1024.0,
        serving == std::string::npos ? "\n" : log.substr(serving).c_str());
    replica->Stop(SIGTERM, seconds(30));
  }
}

}  // namespace
}  // namespace objmem::testing

int main(int argc, char** argv) {
  using namespace objmem::testing;
  const int samples = argc > 1 ? std::atoi(argv[1]) : 1000;
  const int instances = argc > 2 ? std::atoi(argv[2]) : 100'000;
  if (std::optional<std::string> missing = PostgresServer::Missing()) {
    std::cerr << *missing << "\n";
    return 1;
  }
  std::string why;
  std::unique_ptr<PostgresServer> postgres = PostgresServer::Start(why);
  if (postgres == nullptr) {
    std::cerr << why << "\n";
    return 1;
  }
  TempDir dir;
  Propagation(postgres->Uri("propagation"), dir, samples);
  StartUp(postgres->Uri("startup"), dir, instances);
  return 0;
}
