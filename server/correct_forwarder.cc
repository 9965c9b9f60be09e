#include "server/correct_forwarder.h"

#include "absl/strings/str_cat.h"
#include "objmem/status_conversion.h"

namespace objmem::server {

CorrectForwarder::CorrectForwarder(
    storage::MemoryStore& store,
    std::shared_ptr<grpc::ChannelCredentials> credentials)
    : store_(store), credentials_(std::move(credentials)) {}

void CorrectForwarder::Forward(
    const std::string& replica_id, const v1::CorrectRequest& request,
    const std::multimap<grpc::string_ref, grpc::string_ref>& caller,
    std::chrono::system_clock::time_point deadline,
    v1::CorrectResponse* response, std::function<void(absl::Status)> done) {
  absl::StatusOr<std::string> address = store_.ReplicaAddress(replica_id);
  if (!address.ok()) {
    done(absl::IsNotFound(address.status())
             ? absl::NotFoundError(absl::StrCat(
                   "recognition_id '", request.recognition_id().substr(0, 64),
                   "' is from replica ", replica_id.substr(0, 64),
                   ", which no longer serves; send the cloud instead"))
             : address.status());
    return;
  }
  std::shared_ptr<v1::PerceptualMemory::Stub> stub;
  {
    std::lock_guard lock(mutex_);
    std::shared_ptr<v1::PerceptualMemory::Stub>& cached = stubs_[*address];
    if (cached == nullptr) {
      cached = v1::PerceptualMemory::NewStub(
          grpc::CreateChannel(*address, credentials_));
    }
    stub = cached;
  }
  auto context = std::make_shared<grpc::ClientContext>();
  for (const char* header : {"authorization", "x-robot-id"}) {
    auto it = caller.find(header);
    if (it != caller.end()) {
      context->AddMetadata(header,
                           std::string(it->second.data(), it->second.size()));
    }
  }
  context->AddMetadata(kForwardedHeader, "1");
  context->set_deadline(deadline);
  {
    std::lock_guard lock(mutex_);
    ++in_flight_;
  }
  // The callback holds no stub: the channel is released on the forwarder's
  // thread, never on gRPC's own (which gRPC does not allow for the last
  // reference of a channel in use).
  stub->async()->Correct(
      context.get(), &request, response,
      [this, context, address = *address,
       done = std::move(done)](grpc::Status status) mutable {
        if (status.error_code() == grpc::StatusCode::UNAVAILABLE) {
          done(absl::UnavailableError(
              absl::StrCat("the replica holding this recognition, at ", address,
                           ", does not answer: ", status.error_message())));
        } else {
          done(FromGrpcStatus(status));
        }
        context.reset();
        std::lock_guard lock(mutex_);
        if (--in_flight_ == 0) idle_.notify_all();
      });
}

CorrectForwarder::~CorrectForwarder() {
  std::unique_lock lock(mutex_);
  idle_.wait(lock, [&] { return in_flight_ == 0; });
}

}  // namespace objmem::server
