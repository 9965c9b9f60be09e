// Issue 13 §1: a request's cloud from the wire, packed xyz/rgb beside ROS's
// PointCloud2 (x y z, intensity, rgb, ring: 24 bytes a point, as
// tests/point_cloud2_encoding.h lays it out), for the same 1,600-point view
// (fatmug_53.pcd, or the sample cup grown to 1,600 points without the dataset):
// CloudFromProto alone, and with what the server does next to every request
// cloud (PrepareCloud, then GOOD-15 and the colour), and the whole Recognize
// call on a real server. BENCHMARKS.md quotes the medians of 5 repetitions.
#include <benchmark/benchmark.h>
#include <stdlib.h>

#include <filesystem>

#include "absl/strings/str_cat.h"
#include "client/memory_client.h"
#include "cloud_io/cloud_io.h"
#include "objmem/cloud_proto.h"
#include "recognition/cloud_validation.h"
#include "recognition/object_view.h"
#include "server/objmem_server.h"
#include "server/proto_conversion.h"
#include "tests/benchmarks/benchmark_server.h"
#include "tests/server/server_test_support.h"
#include "tests/test_data.h"

namespace objmem {
namespace {

PointCloud View() {
  const std::optional<std::string> root = testing::DatasetRoot();
  const std::string fatmug = root.value_or("") + "/fatmug/fatmug_53.pcd";
  if (root && std::filesystem::exists(fatmug)) {
    return *LoadPointCloudFile(fatmug);
  }
  PointCloud cup =
      *LoadPointCloudFile(testing::SampleDataDir() + "/cup/cup_1.pcd");
  PointCloud grown;
  while (grown.size() < 1600) {
    grown.xyz.insert(grown.xyz.end(), cup.xyz.begin(), cup.xyz.end());
    grown.rgb.insert(grown.rgb.end(), cup.rgb.begin(), cup.rgb.end());
  }
  grown.xyz.resize(3 * 1600);
  grown.rgb.resize(3 * 1600);
  return grown;
}

v1::PointCloud Packed() { return CloudToProto(View()); }

v1::PointCloud Ros() { return testing::RosCloud(View(), {}); }

void Decode(benchmark::State& state, const v1::PointCloud& proto) {
  for (auto _ : state) {
    absl::StatusOr<PointCloud> cloud = server::CloudFromProto(proto, 100'000);
    benchmark::DoNotOptimize(cloud);
  }
  state.counters["points"] = 1600;
}

void DecodeAndDescribe(benchmark::State& state, const v1::PointCloud& proto) {
  const RecognitionOptions options = ServiceDefaultRecognitionOptions();
  for (auto _ : state) {
    absl::StatusOr<PointCloud> prepared =
        PrepareCloud(*server::CloudFromProto(proto, 100'000));
    absl::StatusOr<ObjectView> view = DescribePreparedCloud(*prepared, options);
    benchmark::DoNotOptimize(view);
  }
}

void BM_Decode_Packed(benchmark::State& state) { Decode(state, Packed()); }
void BM_Decode_PointCloud2(benchmark::State& state) { Decode(state, Ros()); }
void BM_DecodeAndDescribe_Packed(benchmark::State& state) {
  DecodeAndDescribe(state, Packed());
}
void BM_DecodeAndDescribe_PointCloud2(benchmark::State& state) {
  DecodeAndDescribe(state, Ros());
}

// The whole Recognize call, on a real server over loopback (100 stored
// instances): what a robot waits for.
void RecognizeCall(benchmark::State& state, const v1::PointCloud& cloud) {
  static auto* server = new testing::BenchmarkServer(
      testing::WithScaledCopies({}, {View()}, 100, 0.001f, 10));
  v1::RecognizeRequest request;
  *request.mutable_cloud() = cloud;
  for (auto _ : state) {
    v1::RecognizeResponse response;
    const grpc::Status status = server->client().stub().Recognize(
        server->client().NewContext().get(), request, &response);
    if (!status.ok()) state.SkipWithError(status.error_message().c_str());
    benchmark::DoNotOptimize(response);
  }
}

void BM_RecognizeCall_Packed(benchmark::State& state) {
  RecognizeCall(state, Packed());
}
void BM_RecognizeCall_PointCloud2(benchmark::State& state) {
  RecognizeCall(state, Ros());
}

BENCHMARK(BM_Decode_Packed)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Decode_PointCloud2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DecodeAndDescribe_Packed)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DecodeAndDescribe_PointCloud2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RecognizeCall_Packed)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RecognizeCall_PointCloud2)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace objmem

BENCHMARK_MAIN();
