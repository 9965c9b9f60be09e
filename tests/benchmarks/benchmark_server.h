#ifndef OBJMEM_TESTS_BENCHMARKS_BENCHMARK_SERVER_H_
#define OBJMEM_TESTS_BENCHMARKS_BENCHMARK_SERVER_H_

// The in-process server the benchmarks call over loopback, and the memories
// they teach it. Not thread-safe: one benchmark thread builds and uses it.

#include <chrono>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "client/memory_client.h"
#include "cloud/point_cloud.h"
#include "server/objmem_server.h"

namespace objmem::testing {

using LabelledViews = std::vector<std::pair<std::string, PointCloud>>;

// The restaurant dataset's first `count` views with their categories;
// empty when the dataset is absent.
LabelledViews DatasetMemory(size_t count);

// `memory` filled up to `count` views with copies of `views` scaled by
// 1 + step·i, in `categories` categories "category-K".
LabelledViews WithScaledCopies(LabelledViews memory,
                               const std::vector<PointCloud>& views,
                               size_t count, float step, int categories);

// objmem's server in this process, on 127.0.0.1 with an OS-chosen port and
// an SQLite memory in a temporary folder (removed with the server), taught
// `memory` before the constructor returns; with a client of it whose calls
// wait at most `deadline`. A failed start or teach aborts the benchmark.
class BenchmarkServer {
 public:
  explicit BenchmarkServer(
      const LabelledViews& memory,
      std::chrono::milliseconds deadline = std::chrono::seconds(60));
  ~BenchmarkServer();
  BenchmarkServer(const BenchmarkServer&) = delete;
  BenchmarkServer& operator=(const BenchmarkServer&) = delete;

  client::MemoryClient& client() { return *client_; }
  std::string address() const;

 private:
  std::string folder_;
  std::unique_ptr<server::ObjmemServer> server_;
  std::unique_ptr<client::MemoryClient> client_;
};

}  // namespace objmem::testing

#endif  // OBJMEM_TESTS_BENCHMARKS_BENCHMARK_SERVER_H_
