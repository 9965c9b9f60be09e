#include "server/server_metrics.h"

#include <cstdio>
#include <iterator>

#include "absl/strings/str_cat.h"

namespace objmem::server {

std::string_view ServerMetrics::RpcName(Rpc rpc) {
  static constexpr std::string_view kNames[] = {
      "Teach",          "Recognize",     "Correct",      "RecognizeStream",
      "ListCategories", "ListInstances", "GetInstance",  "DeleteInstance",
      "ForgetCategory", "GetMemoryInfo", "Backup",       "RecognizeScene",
      "TrackFrame",     "TrackScenes",   "FindObjects",  "AddToken",
      "RevokeToken",    "ListTokens",    "ListAudit",    "ListReview",
      "GetReviewEntry", "AnswerReview",  "ListSessions", "GetSession"};
  static_assert(std::size(kNames) == kRpcCount);
  return rpc < kRpcCount ? kNames[rpc] : "?";
}

std::string_view ServerMetrics::StageName(Stage stage) {
  static constexpr std::string_view kNames[] = {"describe", "search",
                                                "respond"};
  return stage < kStageCount ? kNames[stage] : "?";
}

ServerMetrics::ServerMetrics(std::function<MemoryGauges()> gauges)
    : gauges_(std::move(gauges)) {}

void ServerMetrics::Histogram::Observe(double seconds) {
  size_t bucket = 0;
  while (bucket < kBuckets.size() && seconds > kBuckets[bucket]) ++bucket;
  counts[bucket].fetch_add(1, std::memory_order_relaxed);
  nanos_sum.fetch_add(static_cast<uint64_t>(seconds * 1e9 + 0.5),
                      std::memory_order_relaxed);
}

void ServerMetrics::RecordCall(Rpc rpc, absl::StatusCode code, double seconds) {
  const int c = static_cast<int>(code);
  requests_[rpc][c >= 0 && c < kCodes ? c : 2].fetch_add(
      1, std::memory_order_relaxed);
  latency_[rpc].Observe(seconds);
}

void ServerMetrics::RecordStage(Stage stage, double seconds) {
  stages_[stage].Observe(seconds);
}

void ServerMetrics::RecordCorrectById(bool hit) {
  (hit ? correct_hits_ : correct_misses_)
      .fetch_add(1, std::memory_order_relaxed);
}

void ServerMetrics::RecordCommit(double seconds) { commits_.Observe(seconds); }

void ServerMetrics::RenderHistogram(std::string& out, std::string_view name,
                                    std::string_view labels,
                                    const Histogram& h) {
  uint64_t cumulative = 0;
  const std::string prefix =
      labels.empty() ? "" : absl::StrCat(std::string(labels), ",");
  for (size_t b = 0; b <= kBuckets.size(); ++b) {
    cumulative += h.counts[b].load(std::memory_order_relaxed);
    char bound[32];
    if (b < kBuckets.size()) {
      std::snprintf(bound, sizeof(bound), "%g", kBuckets[b]);
    } else {
      std::snprintf(bound, sizeof(bound), "+Inf");
    }
    absl::StrAppend(&out, std::string(name), "_bucket{", prefix, "le=\"", bound,
                    "\"} ", cumulative, "\n");
  }
  const std::string braces =
      labels.empty() ? "" : absl::StrCat("{", std::string(labels), "}");
  absl::StrAppend(&out, std::string(name), "_sum", braces, " ",
                  h.nanos_sum.load(std::memory_order_relaxed) / 1e9, "\n",
                  std::string(name), "_count", braces, " ", cumulative, "\n");
}

std::string ServerMetrics::Render() const {
  std::string out;
  out +=
      "# HELP objmem_requests_total Calls finished, by RPC and gRPC status.\n"
      "# TYPE objmem_requests_total counter\n";
  for (int r = 0; r < kRpcCount; ++r) {
    for (int c = 0; c < kCodes; ++c) {
      const uint64_t n = requests_[r][c].load(std::memory_order_relaxed);
      if (n == 0) continue;
      absl::StrAppend(
          &out, "objmem_requests_total{rpc=\"",
          std::string(RpcName(static_cast<Rpc>(r))), "\",code=\"",
          absl::StatusCodeToString(static_cast<absl::StatusCode>(c)), "\"} ", n,
          "\n");
    }
  }
  out +=
      "# HELP objmem_request_seconds Latency of finished calls.\n"
      "# TYPE objmem_request_seconds histogram\n";
  for (int r = 0; r < kRpcCount; ++r) {
    RenderHistogram(
        out, "objmem_request_seconds",
        absl::StrCat("rpc=\"", std::string(RpcName(static_cast<Rpc>(r))), "\""),
        latency_[r]);
  }
  out +=
      "# HELP objmem_recognize_stage_seconds A recognition's stages in the "
      "server: describe (decode, check, describe the cloud), search (the "
      "batcher's wait and the search), respond (the answer and its cache "
      "entry).\n"
      "# TYPE objmem_recognize_stage_seconds histogram\n";
  for (int s = 0; s < kStageCount; ++s) {
    RenderHistogram(
        out, "objmem_recognize_stage_seconds",
        absl::StrCat("stage=\"", std::string(StageName(static_cast<Stage>(s))),
                     "\""),
        stages_[s]);
  }
  absl::StrAppend(
      &out,
      "# HELP objmem_correct_by_id_total Correct by recognition_id: cache "
      "hits and misses.\n# TYPE objmem_correct_by_id_total counter\n",
      "objmem_correct_by_id_total{result=\"hit\"} ", correct_hits_.load(), "\n",
      "objmem_correct_by_id_total{result=\"miss\"} ", correct_misses_.load(),
      "\n");
  out +=
      "# HELP objmem_storage_commit_seconds Durable SQLite commit latency.\n"
      "# TYPE objmem_storage_commit_seconds histogram\n";
  RenderHistogram(out, "objmem_storage_commit_seconds", "", commits_);
  const MemoryGauges g = gauges_ ? gauges_() : MemoryGauges{};
  absl::StrAppend(
      &out,
      "# HELP objmem_memory_instances Instances in the memory.\n"
      "# TYPE objmem_memory_instances gauge\nobjmem_memory_instances ",
      g.instances, "\n",
      "# HELP objmem_memory_categories Categories with at least one instance.\n"
      "# TYPE objmem_memory_categories gauge\nobjmem_memory_categories ",
      g.categories, "\n",
      "# HELP objmem_memory_descriptor_bytes RAM held by descriptors.\n"
      "# TYPE objmem_memory_descriptor_bytes gauge\n"
      "objmem_memory_descriptor_bytes ",
      g.descriptor_bytes, "\n",
      "# HELP objmem_memory_balls Balls the search reads (0: a distance that "
      "is not a metric, every row is scanned).\n"
      "# TYPE objmem_memory_balls gauge\nobjmem_memory_balls ",
      g.balls, "\n",
      "# HELP objmem_memory_regroupings_total Degraded balls rebuilt in the "
      "background.\n"
      "# TYPE objmem_memory_regroupings_total counter\n"
      "objmem_memory_regroupings_total ",
      g.regroupings, "\n",
      "# HELP objmem_memory_renumberings_total Rows numbered anew in ball "
      "order in the background, whole passes.\n"
      "# TYPE objmem_memory_renumberings_total counter\n"
      "objmem_memory_renumberings_total ",
      g.renumberings, "\n");
  return out;
}

}  // namespace objmem::server
