#ifndef OBJMEM_SERVER_SERVER_METRICS_H_
#define OBJMEM_SERVER_SERVER_METRICS_H_

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "absl/status/status.h"

namespace objmem::server {

// The server's Prometheus metrics, rendered in the text exposition format
// (version 0.0.4). Lock-free counters; thread-safe.
//
//   objmem_requests_total{rpc,code}       calls finished, by RPC and status
//   objmem_request_seconds{rpc}           latency histogram per RPC
//   objmem_recognize_stage_seconds{stage} where a recognition's time goes in
//                                         the server (histogram per stage)
//   objmem_correct_by_id_total{result}    Correct by recognition_id: hit/miss
//   objmem_storage_commit_seconds         durable commit latency (histogram)
//   objmem_memory_instances               instances in the memory (gauge)
//   objmem_memory_categories              categories with instances (gauge)
//   objmem_memory_descriptor_bytes        RAM held by descriptors: floats,
//                                         byte indexes and balls (gauge)
//   objmem_memory_balls                   balls the search reads (gauge)
//   objmem_memory_regroupings_total       degraded balls rebuilt (counter)
//   objmem_memory_renumberings_total      rows numbered anew in ball order
//                                         in the background (counter)
class ServerMetrics {
 public:
  // The RPCs measured; RecognizeStream counts each message.
  enum Rpc {
    kTeach,
    kRecognize,
    kCorrect,
    kRecognizeStream,
    kListCategories,
    kListInstances,
    kGetInstance,
    kDeleteInstance,
    kForgetCategory,
    kGetMemoryInfo,
    kBackup,
    kRecognizeScene,
    kTrackFrame,
    kTrackScenes,
    kFindObjects,
    kAddToken,
    kRevokeToken,
    kListTokens,
    kListAudit,
    kListReview,
    kGetReviewEntry,
    kAnswerReview,
    kListSessions,
    kGetSession,
    kRpcCount
  };
  static std::string_view RpcName(Rpc rpc);

  // A recognition's stages in the server, one after another (Recognize,
  // each RecognizeStream message): the cloud decoded, checked and described
  // (on the call's thread); waiting for the batcher and the search; the
  // answer written (its proto and its recognition_id's cache entry). The
  // rest of a call's time (objmem_request_seconds) is gRPC's.
  enum Stage { kDescribe, kSearch, kRespond, kStageCount };
  static std::string_view StageName(Stage stage);

  struct MemoryGauges {
    int64_t instances = 0;
    int64_t categories = 0;
    int64_t descriptor_bytes = 0;
    int64_t balls = 0;
    int64_t regroupings = 0;
    int64_t renumberings = 0;
  };

  // `gauges` is read at each scrape.
  explicit ServerMetrics(std::function<MemoryGauges()> gauges);

  void RecordCall(Rpc rpc, absl::StatusCode code, double seconds);
  void RecordStage(Stage stage, double seconds);
  void RecordCorrectById(bool hit);
  void RecordCommit(double seconds);

  std::string Render() const;

 private:
  // Upper bounds (seconds) of the latency buckets; +Inf is implicit.
  static constexpr std::array<double, 12> kBuckets = {
      0.0001, 0.00025, 0.0005, 0.001, 0.0025, 0.005,
      0.01,   0.025,   0.05,   0.1,   0.5,    2.5};
  static constexpr int kCodes = 17;

  struct Histogram {
    std::array<std::atomic<uint64_t>, kBuckets.size() + 1> counts{};
    std::atomic<uint64_t> nanos_sum{0};
    void Observe(double seconds);
  };
  static void RenderHistogram(std::string& out, std::string_view name,
                              std::string_view labels, const Histogram& h);

  const std::function<MemoryGauges()> gauges_;
  std::array<std::array<std::atomic<uint64_t>, kCodes>, kRpcCount> requests_{};
  std::array<Histogram, kRpcCount> latency_;
  std::array<Histogram, kStageCount> stages_;
  std::atomic<uint64_t> correct_hits_{0}, correct_misses_{0};
  Histogram commits_;
};

}  // namespace objmem::server

#endif  // OBJMEM_SERVER_SERVER_METRICS_H_
