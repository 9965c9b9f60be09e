#include "server/call_log.h"

#include <spdlog/spdlog.h>

#include <utility>

#include "objmem/status_conversion.h"

namespace objmem::server {

CallLog::CallLog(ServerMetrics::Rpc rpc, ServerMetrics& metrics,
                 grpc::ServerUnaryReactor* reactor)
    : rpc_(rpc),
      metrics_(metrics),
      reactor_(reactor),
      start_(std::chrono::steady_clock::now()) {}

void CallLog::Admit(storage::Requester requester) {
  requester_ = std::move(requester);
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
  reactor_->Finish(ToGrpcStatus(status));
  return reactor_;
}

}  // namespace objmem::server
