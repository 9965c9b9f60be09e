#ifndef OBJMEM_SERVER_CORRECT_FORWARDER_H_
#define OBJMEM_SERVER_CORRECT_FORWARDER_H_

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "absl/status/status.h"
#include "objmem/v1/perceptual_memory.grpc.pb.h"
#include "storage/memory_store.h"

namespace objmem::server {

// Correct by recognition id on any replica. A recognition's view lives in
// the recognition cache of the replica that made it, and its id names that
// replica (REPLICA_ID.HEX). A Correct that reaches another replica is
// forwarded to it, at the address it registered in the store, with the
// caller's credentials and what is left of its deadline; the replica that
// holds the view stores the instance and answers with its memory_version,
// which the client's next read then waits for wherever it goes. A forwarded
// call is never forwarded again (metadata kForwardedHeader).
//
// Thread-safe. Forward looks the address up in the store, so call it off
// gRPC's callback threads. `done` runs on a gRPC thread and must not block.
// The destructor waits for the calls in flight to finish.
class CorrectForwarder {
 public:
  inline static constexpr const char* kForwardedHeader = "x-objmem-forwarded";

  // `credentials`: how this replica connects to the others.
  CorrectForwarder(storage::MemoryStore& store,
                   std::shared_ptr<grpc::ChannelCredentials> credentials);
  ~CorrectForwarder();
  CorrectForwarder(const CorrectForwarder&) = delete;
  CorrectForwarder& operator=(const CorrectForwarder&) = delete;

  // Sends `request` to replica `replica_id`; `done` gets its status with
  // `response` filled in. NotFound when the replica is unknown (restarted:
  // its cache is gone) or does not hold the recognition; Unavailable when it
  // does not answer.
  void Forward(const std::string& replica_id, const v1::CorrectRequest& request,
               const std::multimap<grpc::string_ref, grpc::string_ref>& caller,
               std::chrono::system_clock::time_point deadline,
               v1::CorrectResponse* response,
               std::function<void(absl::Status)> done);

 private:
  storage::MemoryStore& store_;
  const std::shared_ptr<grpc::ChannelCredentials> credentials_;
  std::mutex mutex_;
  std::condition_variable idle_;
  int in_flight_ = 0;  // guarded by mutex_
  std::map<std::string, std::shared_ptr<v1::PerceptualMemory::Stub>> stubs_;
};

}  // namespace objmem::server

#endif  // OBJMEM_SERVER_CORRECT_FORWARDER_H_
