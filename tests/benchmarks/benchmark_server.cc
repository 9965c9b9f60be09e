#include "tests/benchmarks/benchmark_server.h"

#include <stdlib.h>

#include <cstdio>
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "cloud_io/cloud_io.h"
#include "tests/test_data.h"

namespace objmem::testing {

LabelledViews DatasetMemory(size_t count) {
  LabelledViews memory;
  if (const std::optional<std::string> root = DatasetRoot()) {
    const std::vector<std::string> files = DatasetViews(*root);
    for (size_t i = 0; i < files.size() && memory.size() < count; ++i) {
      memory.emplace_back(files[i].substr(0, files[i].find('/')),
                          *LoadPointCloudFile(*root + "/" + files[i]));
    }
  }
  return memory;
}

LabelledViews WithScaledCopies(LabelledViews memory,
                               const std::vector<PointCloud>& views,
                               size_t count, float step, int categories) {
  for (size_t i = 0; memory.size() < count; ++i) {
    PointCloud scaled = views[i % views.size()];
    for (float& value : scaled.xyz) value *= 1.0f + step * i;
    memory.emplace_back(absl::StrCat("category-", i % categories), scaled);
  }
  return memory;
}

BenchmarkServer::BenchmarkServer(const LabelledViews& memory,
                                 std::chrono::milliseconds deadline) {
  server::TuneProcessForServing();  // as objmem-server's main
  char folder[] = "/tmp/objmem-benchmark-XXXXXX";
  server::ServerOptions options;
  options.listen = "127.0.0.1:0";
  options.storage.data_dir = mkdtemp(folder);
  folder_ = folder;
  absl::StatusOr<std::unique_ptr<server::ObjmemServer>> started =
      server::ObjmemServer::Start(options);
  if (!started.ok()) {
    std::fprintf(stderr, "the benchmark's server: %s\n",
                 started.status().ToString().c_str());
    std::abort();
  }
  server_ = *std::move(started);
  (void)server_->WaitUntilLoaded();
  client_ =
      std::make_unique<client::MemoryClient>(address(), "benchmark", deadline);
  for (const auto& [label, cloud] : memory) {
    if (absl::StatusOr<int64_t> id = client_->Teach(label, cloud); !id.ok()) {
      std::fprintf(stderr, "the benchmark's memory: %s\n",
                   id.status().ToString().c_str());
      std::abort();
    }
  }
}

BenchmarkServer::~BenchmarkServer() {
  server_->Shutdown(std::chrono::milliseconds(0));
  std::filesystem::remove_all(folder_);
}

std::string BenchmarkServer::address() const {
  return absl::StrCat("127.0.0.1:", server_->port());
}

}  // namespace objmem::testing
