#include "server/call_log.h"

#include <spdlog/spdlog.h>

#include <utility>

#include "objmem/status_conversion.h"

namespace objmem::server {

CallLog::CallLog(ServerMetrics::Rpc rpc, ServerMetrics& metrics,
                 grpc::CallbackServerContext& context)
    : rpc_(rpc),
      metrics_(metrics),
      context_(context),
      reactor_(context.DefaultReactor()),
      start_(std::chrono::steady_clock::now()) {}

void CallLog::Admit(storage::Requester requester,
                    RobotAdmission::Ticket ticket) {
  requester_ = std::move(requester);
  ticket_ = std::move(ticket);
  admitted_ = true;
}

grpc::ServerUnaryReactor* CallLog::Finish(const absl::Status& status) {
  const auto micros = std::chrono::duration_cast<std::chrono::microseconds>(
                          std::chrono::steady_clock::now() - start_)
                          .count();
  metrics_.RecordCall(rpc_, status.code(), micros / 1e6);
  if (status.ok()) {
    spdlog::debug("rpc={} robot={} code=OK micros={}",
                  ServerMetrics::RpcName(rpc_), robot(), micros);
  } else {
    spdlog::warn("rpc={} robot={} code={} micros={} message=\"{}\"",
                 ServerMetrics::RpcName(rpc_), robot(),
                 absl::StatusCodeToString(status.code()), micros,
                 std::string(status.message()));
  }
  ticket_.Release();
  if (std::optional<std::chrono::milliseconds> wait = RetryPushback(status)) {
    context_.AddTrailingMetadata(kRetryPushbackKey,
                                 std::to_string(wait->count()));
  }
  reactor_->Finish(ToGrpcStatus(status));
  return reactor_;
}

}  // namespace objmem::server
