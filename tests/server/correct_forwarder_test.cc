// CorrectForwarder against a stand-in replica (a gRPC service that answers
// Correct only and records what it got): the call goes once, marked as
// forwarded, with the caller's credentials and deadline; an unknown replica
// is NotFound and one that does not answer Unavailable naming its address.
#include "server/correct_forwarder.h"

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <future>
#include <mutex>
#include <vector>

#include "absl/strings/str_cat.h"
#include "client/memory_client.h"
#include "server/objmem_server.h"
#include "storage/sqlite_memory_store.h"
#include "storage/storage.h"
#include "tests/postgres_server.h"
#include "tests/test_data.h"

namespace objmem::server {
namespace {

class StandInReplica final : public v1::PerceptualMemory::Service {
 public:
  struct Call {
    std::string label, recognition_id, authorization, robot, forwarded;
    std::chrono::system_clock::time_point deadline;
  };

  grpc::Status Correct(grpc::ServerContext* context,
                       const v1::CorrectRequest* request,
                       v1::CorrectResponse* response) override {
    const auto header = [&](const char* name) {
      auto it = context->client_metadata().find(name);
      return it == context->client_metadata().end()
                 ? std::string()
                 : std::string(it->second.data(), it->second.size());
    };
    std::lock_guard lock(mutex_);
    calls_.push_back({request->label(), request->recognition_id(),
                      header("authorization"), header("x-robot-id"),
                      header(CorrectForwarder::kForwardedHeader),
                      context->deadline()});
    if (request->label() == "refused") {
      return grpc::Status(grpc::StatusCode::NOT_FOUND, "expired here");
    }
    response->set_instance_id(42);
    response->set_memory_version(7);
    return grpc::Status::OK;
  }

  std::vector<Call> calls() {
    std::lock_guard lock(mutex_);
    return calls_;
  }

 private:
  std::mutex mutex_;
  std::vector<Call> calls_;
};

class CorrectForwarderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    grpc::ServerBuilder builder;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(),
                             &port_);
    builder.RegisterService(&replica_);
    server_ = builder.BuildAndStart();
    ASSERT_NE(server_, nullptr);
    auto store = storage::SqliteMemoryStore::Open(dir_.path(), 0, "origin");
    ASSERT_TRUE(store.ok()) << store.status();
    store_ = *std::move(store);
    ASSERT_TRUE(
        store_->RegisterReplica("127.0.0.1:" + std::to_string(port_)).ok());
    forwarder_ = std::make_unique<CorrectForwarder>(
        *store_, grpc::InsecureChannelCredentials());
  }
  void TearDown() override { server_->Shutdown(); }

  // Forward and wait for its status.
  absl::Status Forward(const std::string& replica, const std::string& label,
                       v1::CorrectResponse& response,
                       std::chrono::system_clock::time_point deadline =
                           std::chrono::system_clock::now() +
                           std::chrono::seconds(10)) {
    v1::CorrectRequest request;
    request.set_label(label);
    request.set_recognition_id(replica + ".00ff");
    const std::string token = "Bearer objmem_abc", robot = "arm-7";
    std::multimap<grpc::string_ref, grpc::string_ref> caller = {
        {"authorization", token}, {"x-robot-id", robot}};
    std::promise<absl::Status> done;
    forwarder_->Forward(replica, request, caller, deadline, &response,
                        [&](absl::Status status) { done.set_value(status); });
    return done.get_future().get();
  }

  testing::TempDir dir_;
  StandInReplica replica_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
  std::unique_ptr<storage::SqliteMemoryStore> store_;
  std::unique_ptr<CorrectForwarder> forwarder_;
};

TEST_F(CorrectForwarderTest, ForwardsOnceWithTheCallersCredentials) {
  v1::CorrectResponse response;
  const auto deadline =
      std::chrono::system_clock::now() + std::chrono::seconds(10);
  const absl::Status status = Forward("origin", "mug", response, deadline);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(response.instance_id(), 42);
  EXPECT_EQ(response.memory_version(), 7);
  const std::vector<StandInReplica::Call> calls = replica_.calls();
  ASSERT_EQ(calls.size(), 1u);
  EXPECT_EQ(calls[0].label, "mug");
  EXPECT_EQ(calls[0].recognition_id, "origin.00ff");
  EXPECT_EQ(calls[0].authorization, "Bearer objmem_abc");
  EXPECT_EQ(calls[0].robot, "arm-7");
  EXPECT_EQ(calls[0].forwarded, "1");  // the receiver never forwards again
  // What is left of the caller's deadline (as gRPC carries it, rounded to
  // its timeout units), not a fresh one.
  EXPECT_LT(calls[0].deadline, deadline + std::chrono::seconds(1));
  EXPECT_GT(calls[0].deadline, deadline - std::chrono::seconds(1));
}

TEST_F(CorrectForwarderTest, TheOriginsRefusalComesBack) {
  v1::CorrectResponse response;
  const absl::Status status = Forward("origin", "refused", response);
  EXPECT_EQ(status.code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(status.message(), "expired here");
  EXPECT_EQ(replica_.calls().size(), 1u);
}

TEST_F(CorrectForwarderTest, AnUnknownReplicaIsNotFound) {
  v1::CorrectResponse response;
  const absl::Status status = Forward("restarted", "mug", response);
  EXPECT_EQ(status.code(), absl::StatusCode::kNotFound);
  EXPECT_NE(status.message().find("no longer serves"), std::string::npos)
      << status;
  EXPECT_TRUE(replica_.calls().empty());
}

// The receiving side, in a real server sharing a PostgreSQL memory with
// replica "origin" (a stand-in registered there): a Correct by an id of
// "origin" goes to the stand-in, once; the same call marked as forwarded is
// answered here, from this replica's own cache (which does not hold it),
// and never goes out again.
TEST(CorrectForwarderServerTest, AServerForwardsAnUnmarkedCallOnlyOnce) {
  OBJMEM_START_POSTGRES(postgres);
  StandInReplica stand_in;
  int port = 0;
  grpc::ServerBuilder builder;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(),
                           &port);
  builder.RegisterService(&stand_in);
  std::unique_ptr<grpc::Server> origin = builder.BuildAndStart();
  ASSERT_NE(origin, nullptr);
  testing::TempDir dir;
  storage::StorageLocation location;
  location.data_dir = dir.path();
  location.database = postgres->Uri();
  absl::StatusOr<storage::Storage> origin_storage =
      storage::OpenStorage(location, "origin");
  ASSERT_TRUE(origin_storage.ok()) << origin_storage.status();
  ASSERT_TRUE(origin_storage->memory
                  ->RegisterReplica("127.0.0.1:" + std::to_string(port))
                  .ok());

  server::ServerOptions options;
  options.listen = "127.0.0.1:0";
  options.storage = location;
  absl::StatusOr<std::unique_ptr<ObjmemServer>> server =
      ObjmemServer::Start(options);
  ASSERT_TRUE(server.ok()) << server.status();
  ASSERT_TRUE((*server)->WaitUntilLoaded().ok());
  client::MemoryClient client(absl::StrCat("127.0.0.1:", (*server)->port()),
                              "arm-7", std::chrono::seconds(10));
  v1::CorrectRequest request;
  request.set_label("mug");
  request.set_recognition_id("origin.00ff");

  v1::CorrectResponse forwarded;
  grpc::Status status =
      client.stub().Correct(client.NewContext().get(), request, &forwarded);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(forwarded.instance_id(), 42);  // the stand-in's answer
  ASSERT_EQ(stand_in.calls().size(), 1u);
  EXPECT_EQ(stand_in.calls()[0].forwarded, "1");

  std::unique_ptr<grpc::ClientContext> marked = client.NewContext();
  marked->AddMetadata(CorrectForwarder::kForwardedHeader, "1");
  v1::CorrectResponse here;
  status = client.stub().Correct(marked.get(), request, &here);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_NE(status.error_message().find("unknown or expired"),
            std::string::npos)
      << status.error_message();
  EXPECT_EQ(stand_in.calls().size(), 1u) << "a forwarded call went out again";
  (*server)->Shutdown(std::chrono::milliseconds(0));
  origin->Shutdown();
}

// Nothing listens on 127.0.0.1:1 (a privileged port no test server takes).
TEST(CorrectForwarderAloneTest, AReplicaThatDoesNotAnswerIsUnavailable) {
  testing::TempDir dir;
  auto store = storage::SqliteMemoryStore::Open(dir.path(), 0, "gone");
  ASSERT_TRUE(store.ok()) << store.status();
  ASSERT_TRUE((*store)->RegisterReplica("127.0.0.1:1").ok());
  CorrectForwarder forwarder(**store, grpc::InsecureChannelCredentials());
  v1::CorrectRequest request;
  request.set_label("mug");
  request.set_recognition_id("gone.00ff");
  v1::CorrectResponse response;
  std::promise<absl::Status> done;
  forwarder.Forward("gone", request, {},
                    std::chrono::system_clock::now() + std::chrono::seconds(5),
                    &response,
                    [&](absl::Status status) { done.set_value(status); });
  const absl::Status status = done.get_future().get();
  EXPECT_EQ(status.code(), absl::StatusCode::kUnavailable) << status;
  EXPECT_NE(status.message().find("at 127.0.0.1:1, does not answer"),
            std::string::npos)
      << status;
}

}  // namespace
}  // namespace objmem::server
