#ifndef OBJMEM_SERVER_CALL_LOG_H_
#define OBJMEM_SERVER_CALL_LOG_H_

#include <grpcpp/server_context.h>
#include <grpcpp/support/server_callback.h>

#include <chrono>
#include <string>

#include "absl/status/status.h"
#include "server/robot_admission.h"
#include "server/server_metrics.h"
#include "storage/audit_trail.h"

namespace objmem::server {

// One unary call from admission to its answer: who made it and the share
// of the server it holds (its robot's admission ticket, freed at Finish),
// and, at Finish, its status converted once by ToGrpcStatus (a refusal's
// push-back as trailing metadata), counted in the metrics
// (objmem_requests_total, objmem_request_seconds) and logged (one line per
// call at debug level, failures at warning level, with the robot and the
// time taken).
//
// Thread contract: created on the call's gRPC thread; Admit before the call
// is handed on; Finish exactly once, on whichever thread ends the call
// (callers hold it by shared_ptr across their continuations).
class CallLog {
 public:
  CallLog(ServerMetrics::Rpc rpc, ServerMetrics& metrics,
          grpc::CallbackServerContext& context);
  CallLog(const CallLog&) = delete;
  CallLog& operator=(const CallLog&) = delete;

  // Who the caller is, and its robot's ticket, once admitted.
  void Admit(storage::Requester requester, RobotAdmission::Ticket ticket);
  bool admitted() const { return admitted_; }
  const storage::Requester& requester() const { return requester_; }
  const std::string& robot() const { return requester_.robot_id; }

  // Answers the call with `status`, logged and counted; returns its
  // reactor, for a handler that finishes at once.
  grpc::ServerUnaryReactor* Finish(const absl::Status& status);

  grpc::ServerUnaryReactor* reactor() const { return reactor_; }

 private:
  const ServerMetrics::Rpc rpc_;
  ServerMetrics& metrics_;
  grpc::CallbackServerContext& context_;
  grpc::ServerUnaryReactor* const reactor_;
  const std::chrono::steady_clock::time_point start_;
  storage::Requester requester_;
  RobotAdmission::Ticket ticket_;
  bool admitted_ = false;
};

}  // namespace objmem::server

#endif  // OBJMEM_SERVER_CALL_LOG_H_
