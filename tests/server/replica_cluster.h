#ifndef OBJMEM_TESTS_SERVER_REPLICA_CLUSTER_H_
#define OBJMEM_TESTS_SERVER_REPLICA_CLUSTER_H_

// objmem-server replicas (the real binary) sharing one memory in a real
// PostgreSQL 15, robots storming them, and the check that every replica
// holds exactly what was acknowledged: what the replication and network
// fault tests share.

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "tests/fault_proxy.h"
#include "tests/postgres_server.h"
#include "tests/server/server_test_support.h"

namespace objmem::testing {

// A view no other teach of the test sends: a sample view with a few of its
// points dropped, by `seed`.
PointCloud DistinctView(int seed);

class Cluster {
 public:
  // With `through_proxies`, each replica reaches the database through a
  // FaultProxy of its own (kept across its restarts).
  explicit Cluster(PostgresServer& postgres,
                   std::vector<std::string> flags = {},
                   const std::string& database = "objmem",
                   bool through_proxies = false);

  // Starts replica `i`, waiting until it serves. Started again (after a
  // kill), it listens on the port it had, so robots that targeted it reach
  // it again.
  void Start(size_t i);
  ServerProcess& replica(size_t i) { return *replicas_[i]; }
  FaultProxy& proxy(size_t i) { return *proxies_[i]; }
  size_t size() const { return replicas_.size(); }
  PostgresServer& postgres() { return postgres_; }
  const std::string& database() const { return database_; }
  // The URI replica `i` was given (its proxy's port, when it has one).
  std::string uri(size_t i) const;
  // postgresql://objmem@127.0.0.1:PORT/DATABASE as the replica names it in
  // its errors.
  std::string display(size_t i) const;

  // ipv4:A,B,C over every replica started.
  std::string Target() const;

 private:
  PostgresServer& postgres_;
  TempDir dir_;
  const std::string database_;
  const std::string uri_;
  const std::vector<std::string> flags_;
  const bool through_proxies_;
  std::vector<std::unique_ptr<FaultProxy>> proxies_;
  std::vector<std::unique_ptr<ServerProcess>> replicas_;
};

// Polls `reached` until it holds: false after `deadline`, which only turns
// progress that never comes into a failure (it is no speed figure).
bool Eventually(const std::function<bool()>& reached,
                std::chrono::milliseconds deadline = std::chrono::seconds(60));

struct Acknowledged {
  std::mutex mutex;
  std::map<int64_t, std::string> labels;  // instance id -> label
  int64_t version = 0;                    // the highest acknowledged
  void Add(int64_t id, const std::string& label, int64_t at);
};

// Robots teaching and recognizing through `target` until `stop`; each
// Recognize right after a Teach must find that instance. Counts failures
// by kind (an Unavailable Teach is retried; anything else fails the test)
// and times every Teach.
struct Storm {
  std::chrono::milliseconds deadline{10'000};
  // Each robot's pause after a Teach (a robot does more than teach).
  std::chrono::milliseconds pause{0};
  std::atomic<bool> stop{false};
  std::atomic<int> teaches{0}, teach_unavailable{0}, teach_other{0};
  std::atomic<int> recognitions{0}, recognition_failures{0}, not_found{0};
  std::vector<std::thread> robots;

  std::mutex mutex;                      // guards what follows
  std::vector<double> teach_ms;          // every Teach, answered or not
  std::vector<std::string> unavailable;  // the first few messages
  std::chrono::steady_clock::time_point first_unavailable{};

  // Stops the robots if Stop was not called (a failed assertion left the
  // test early): a joinable thread's destructor would end the process
  // before the cluster and the database were stopped.
  ~Storm() { Stop(); }
  void Start(const std::string& target, int robot_count, Acknowledged& acked,
             bool recognize_after_teach = true);
  void Stop();
  // The longest Teach, and the q-quantile of all.
  double LongestTeachMs();
  double TeachQuantileMs(double q);
};

// Robots recognizing views taught before they start, through `target`,
// until Stop; any failure fails the test.
struct Watchers {
  std::atomic<bool> stop{false};
  std::atomic<int> watched{0}, failures{0};
  std::vector<std::thread> threads;
  std::mutex mutex;
  std::vector<double> recognize_ms;

  ~Watchers() { Stop(); }  // as ~Storm
  void Start(const std::string& target, int count,
             const std::vector<PointCloud>& views);
  void Stop();
  double QuantileMs(double q);
};

// Every replica serves every acknowledged instance (ids, labels,
// provenance and bit-identical descriptors), at the same memory version and
// with the same count, which is the database's: nothing is held twice. A
// write that failed UNAVAILABLE because the connection died during its
// COMMIT may have been stored all the same: at most `unacknowledged` such
// extras.
void ExpectIdenticalMemories(Cluster& cluster, Acknowledged& acked,
                             int unacknowledged = 0);

// The q-quantile of `values` (sorted in place).
double Quantile(std::vector<double>& values, double q);

}  // namespace objmem::testing

#endif  // OBJMEM_TESTS_SERVER_REPLICA_CLUSTER_H_
