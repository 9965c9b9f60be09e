#include "server/objmem_server.h"

#include <fcntl.h>
#include <grpc/grpc.h>
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>
#include <grpcpp/resource_quota.h>
#include <grpcpp/security/server_credentials.h>
#include <grpcpp/server_builder.h>
#include <malloc.h>
#include <openssl/rand.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "objmem/loopback_address.h"
#include "recognition/object_view.h"
#include "server/auth.h"

namespace objmem::server {
namespace {

// ServerOptions::admin_token_file: the first admin token, made when the
// memory has none, its secret written to a new file only its owner reads.
absl::Status MakeFirstAdminToken(storage::TokenStore& tokens,
                                 const std::string& path) {
  absl::StatusOr<size_t> count = tokens.Count();
  if (!count.ok()) return count.status();
  if (*count > 0) {
    spdlog::info("admin_token_file {} not written: the memory has {} tokens",
                 path, *count);
    return absl::OkStatus();
  }
  const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) {
    return absl::FailedPreconditionError(absl::StrCat(
        "admin_token_file: cannot create ", path, " (", std::strerror(errno),
        "); it must be a new file in an existing folder"));
  }
  absl::StatusOr<storage::NewToken> made =
      tokens.Add("admin", "admin", 0, {}, storage::LocalOperator());
  if (!made.ok()) {
    close(fd);
    unlink(path.c_str());
    return made.status();
  }
  const std::string line = made->secret + "\n";
  const bool written = write(fd, line.data(), line.size()) ==
                           static_cast<ssize_t>(line.size()) &&
                       fsync(fd) == 0;
  close(fd);
  if (!written) {
    (void)tokens.Revoke("admin", storage::LocalOperator());
    unlink(path.c_str());
    return absl::InternalError(
        absl::StrCat("admin_token_file: cannot write ", path));
  }
  spdlog::info("the first admin token (robot admin, sha256 {}) is in {}",
               made->record.sha256_prefix, path);
  return absl::OkStatus();
}

constexpr const char* kServiceName = "objmem.v1.PerceptualMemory";
// Instances a start-up hands the memory at a time: a few MB of values.
constexpr size_t kLoadBatch = 1024;

// The configuration to run with: the requested one, else the stored one,
// else the defaults. Sets `redescribe` when the stored instances must be
// described anew.
absl::StatusOr<RecognitionOptions> ChooseConfiguration(
    const ServerOptions& options, storage::MemoryStore& store,
    bool& redescribe) {
  absl::StatusOr<std::optional<std::string>> stored = store.Configuration();
  if (!stored.ok()) return stored.status();
  redescribe = false;
  std::optional<RecognitionOptions> parsed;
  if (*stored) {
    absl::StatusOr<RecognitionOptions> read = ParseRecognitionOptions(**stored);
    if (!read.ok()) {
      return absl::FailedPreconditionError(
          absl::StrCat("the stored configuration '", **stored,
                       "' cannot be read: ", read.status().message()));
    }
    parsed = *read;
  }
  if (!options.recognition) {
    return parsed ? *parsed : ServiceDefaultRecognitionOptions();
  }
  if (absl::Status valid = ValidateRecognitionOptions(*options.recognition);
      !valid.ok()) {
    return valid;
  }
  // Compared in today's text form: a configuration stored before a key
  // existed reads with that key's default.
  const std::string requested =
      DescribeRecognitionOptions(*options.recognition);
  if (parsed && DescribeRecognitionOptions(*parsed) != requested) {
    if (!options.redescribe) {
      return absl::FailedPreconditionError(absl::StrCat(
          store.location(), " was built with '",
          DescribeRecognitionOptions(*parsed),
          "' but the server is configured with '", requested,
          "'; start with the stored configuration, or set redescribe to "
          "describe every stored instance anew under the new one"));
    }
    redescribe = true;
  }
  return *options.recognition;
}

// TLS from the PEM contents, or plaintext (LoadTransportSecurity allowed it).
std::shared_ptr<grpc::ServerCredentials> TransportCredentials(
    const std::optional<TlsPem>& tls) {
  if (!tls) return grpc::InsecureServerCredentials();
  grpc::SslServerCredentialsOptions ssl(
      GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE);
  ssl.pem_key_cert_pairs.push_back({tls->key, tls->cert});
  if (!tls->client_ca.empty()) {
    ssl.pem_root_certs = tls->client_ca;
    ssl.client_certificate_request =
        GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
  }
  return grpc::SslServerCredentials(ssl);
}

// How this replica connects to the others (to forward a Correct): as they
// listen. With TLS it trusts the client CA, else its own certificate (a
// fleet's replicas share one certificate or one CA), and presents its own
// certificate where clients must.
std::shared_ptr<grpc::ChannelCredentials> PeerCredentials(
    const std::optional<TlsPem>& tls) {
  if (!tls) return grpc::InsecureChannelCredentials();
  grpc::SslCredentialsOptions ssl;
  ssl.pem_root_certs = tls->cert;
  if (!tls->client_ca.empty()) {
    ssl.pem_root_certs = tls->client_ca;
    ssl.pem_cert_chain = tls->cert;
    ssl.pem_private_key = tls->key;
  }
  return grpc::SslCredentials(ssl);
}

// Where the other replicas reach this one.
std::string AdvertisedAddress(const ServerOptions& options, int port) {
  if (!options.advertise.empty()) return options.advertise;
  std::string host = options.listen.substr(0, options.listen.rfind(':'));
  if (IsWildcardHost(host)) {
    char name[256] = {};
    gethostname(name, sizeof(name) - 1);
    host = name;
  }
  return absl::StrCat(host, ":", port);
}

// A replica's id: fresh at every start, so a restarted replica is a new
// one (its recognition cache is gone too).
std::string NewReplicaId() {
  unsigned char bytes[6];
  RAND_bytes(bytes, sizeof(bytes));
  return absl::BytesToHexString(
      std::string(reinterpret_cast<const char*>(bytes), sizeof(bytes)));
}

}  // namespace

void TuneProcessForServing() {
  absl::SetMutexDeadlockDetectionMode(absl::OnDeadlockCycle::kIgnore);
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  if (tunables != nullptr && std::string_view(tunables).find("glibc.malloc.") !=
                                 std::string_view::npos) {
    return;
  }
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 64 << 20);
}

absl::StatusOr<std::unique_ptr<ObjmemServer>> ObjmemServer::Start(
    const ServerOptions& options) {
  absl::StatusOr<std::optional<TlsPem>> tls =
      LoadTransportSecurity(options.tls, {options.listen, options.http_listen});
  if (!tls.ok()) return tls.status();
  std::unique_ptr<ObjmemServer> server(new ObjmemServer());
  server->replica_id_ = NewReplicaId();
  absl::StatusOr<storage::Storage> storage =
      storage::OpenStorage(options.storage, server->replica_id_);
  if (!storage.ok()) return storage.status();
  server->store_ = std::move(storage->memory);
  server->tokens_ = std::move(storage->tokens);
  server->sighting_store_ = std::move(storage->sightings);
  server->audit_trail_ = std::move(storage->audit);
  server->review_queue_ = std::move(storage->review);
  if (!options.admin_token_file.empty()) {
    if (absl::Status made =
            MakeFirstAdminToken(*server->tokens_, options.admin_token_file);
        !made.ok()) {
      return made;
    }
  }

  bool redescribe = false;
  absl::StatusOr<RecognitionOptions> recognition =
      ChooseConfiguration(options, *server->store_, redescribe);
  if (!recognition.ok()) return recognition.status();
  absl::StatusOr<std::unique_ptr<PerceptualMemory>> memory =
      PerceptualMemory::Create(*recognition);
  if (!memory.ok()) return memory.status();
  server->memory_ = *std::move(memory);
  absl::StatusOr<std::optional<std::string>> stored =
      server->store_->Configuration();
  if (!stored.ok()) return stored.status();
  if (!*stored) {
    if (absl::Status saved = server->store_->SetConfiguration(
            DescribeRecognitionOptions(*recognition));
        !saved.ok()) {
      return saved;
    }
  }
  server->cache_ = std::make_unique<RecognitionCache>(
      options.recognition_cache_size, options.recognition_cache_ttl,
      server->replica_id_);
  server->forwarder_ = std::make_unique<CorrectForwarder>(
      *server->store_, PeerCredentials(*tls));
  PerceptualMemory* memory_view = server->memory_.get();
  server->metrics_ = std::make_unique<ServerMetrics>([memory_view] {
    const int64_t instances = static_cast<int64_t>(memory_view->size());
    const PerceptualMemory::BallStats balls = memory_view->Balls();
    return ServerMetrics::MemoryGauges{
        instances,
        static_cast<int64_t>(memory_view->Categories().size()),
        static_cast<int64_t>(memory_view->DescriptorBytes()),
        static_cast<int64_t>(balls.balls),
        static_cast<int64_t>(balls.regroupings),
        static_cast<int64_t>(balls.renumberings)};
  });
  server->pipeline_ = std::make_unique<WritePipeline>(
      *server->store_, *server->memory_, *server->metrics_);
  server->sightings_ = std::make_unique<SightingRecorder>(
      *server->sighting_store_, options.sightings);
  server->audit_ =
      std::make_unique<AuditKeeper>(*server->audit_trail_, options.audit);
  server->review_ = std::make_unique<ReviewCollector>(
      *server->review_queue_, options.review, server->replica_id_);
  server->service_ = std::make_unique<PerceptualMemoryService>(
      *server->memory_, *server->pipeline_, *server->store_, *server->cache_,
      *server->metrics_, server->tokens_.get(), options.auth,
      *server->forwarder_, *server->sightings_, *server->audit_trail_,
      *server->review_, *server->review_queue_, options.limits);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  builder.AddListeningPort(options.listen, TransportCredentials(*tls),
                           &server->port_);
  builder.SetMaxReceiveMessageSize(options.limits.max_message_bytes);
  // gRPC sets SO_REUSEPORT by default: a second server on the same port
  // would silently share its traffic, each with its own memory. Refuse.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  if (options.max_threads > 0) {
    grpc::ResourceQuota quota("objmem");
    quota.SetMaxThreads(options.max_threads);
    builder.SetResourceQuota(quota);
  }
  builder.RegisterService(server->service_.get());
  server->server_ = builder.BuildAndStart();
  if (server->server_ == nullptr || server->port_ == 0) {
    return absl::UnavailableError(
        absl::StrCat("cannot listen on ", options.listen,
                     " (address in use, or not a host:port)"));
  }
  if (!options.http_listen.empty()) {
    if (absl::Status http = server->StartHttp(options); !http.ok()) {
      return http;
    }
  }
  grpc::HealthCheckServiceInterface* health =
      server->server_->GetHealthCheckService();
  health->SetServingStatus(false);
  if (absl::Status registered = server->store_->RegisterReplica(
          AdvertisedAddress(options, server->port_));
      !registered.ok()) {
    return registered;
  }
  health->SetServingStatus(kServiceName, false);
  absl::StatusOr<AuthState> auth = server->service_->authenticator().State();
  if (!auth.ok()) return auth.status();
  spdlog::info("replica {} listening on {} (port {}, {}, auth {}); loading {}",
               server->replica_id_, options.listen, server->port_,
               *tls ? "TLS" : "plaintext: loopback only",
               DescribeAuthState(*auth), server->store_->location());
  server->loader_ =
      std::thread([s = server.get(), redescribe] { s->Load(redescribe); });
  return server;
}

std::shared_ptr<grpc::Channel> ObjmemServer::InProcessChannel() const {
  grpc::ChannelArguments arguments;
  arguments.SetMaxReceiveMessageSize(-1);
  arguments.SetMaxSendMessageSize(-1);
  return server_->InProcessChannel(arguments);
}

absl::Status ObjmemServer::StartHttp(const ServerOptions& options) {
  http::HttpOptions http;
  http.listen = options.http_listen;
  http.tls = options.tls;
  http.max_body_bytes = static_cast<size_t>(options.limits.max_message_bytes);
  http.cross_site = options.http_cross_site;
  // What the API serves without a service call (/metrics, a decoded
  // upload) needs the role of a reader where tokens are required.
  http::HttpGateway::Authorize authorize =
      [authenticator = Authenticator(tokens_.get(), options.auth)](
          const std::string& authorization) -> absl::Status {
    absl::StatusOr<AuthState> state = authenticator.State();
    if (!state.ok()) return state.status();
    if (!state->tokens_required()) return absl::OkStatus();
    const std::string key = "authorization";
    Authenticator::Metadata metadata;
    if (!authorization.empty()) metadata.emplace(key, authorization);
    return authenticator.Authenticate(metadata, ServerMetrics::kGetMemoryInfo)
        .status();
  };
  ServerMetrics* metrics = metrics_.get();
  absl::StatusOr<std::unique_ptr<http::HttpGateway>> gateway =
      http::HttpGateway::Start(
          http, InProcessChannel(),
          [metrics, service = service_.get()] {
            return metrics->Render() + service->admission().Render() +
                   service->fair_queue().Render();
          },
          std::move(authorize));
  if (!gateway.ok()) {
    return absl::Status(
        gateway.status().code(),
        absl::StrCat("http_listen: ", gateway.status().message()));
  }
  http_ = *std::move(gateway);
  return absl::OkStatus();
}

void ObjmemServer::Load(bool redescribe) {
  const auto start = std::chrono::steady_clock::now();
  absl::Status status;
  if (redescribe) {
    std::vector<std::pair<InstanceId, ObjectView>> views;
    status = store_->LoadClouds([&](InstanceId id, PointCloud cloud) {
      absl::StatusOr<ObjectView> view =
          DescribeObjectView(std::move(cloud), memory_->options());
      if (!view.ok()) {
        return absl::FailedPreconditionError(
            absl::StrCat("instance ", id,
                         " cannot be re-described: ", view.status().message()));
      }
      views.emplace_back(id, *std::move(view));
      return absl::OkStatus();
    });
    if (status.ok()) {
      status = store_->UpdateViews(
          views, DescribeRecognitionOptions(memory_->options()),
          storage::LocalOperator());
    }
    if (status.ok()) spdlog::info("re-described {} instances", views.size());
  }
  if (status.ok()) {
    // The rows are grouped into balls once, after the last is in; they
    // come in batches, whose values the memory copies on every core.
    memory_->BeginBulkInsert();
    std::vector<Instance> batch;
    const auto insert_batch = [&]() -> absl::Status {
      absl::Status inserted = memory_->Insert(batch);
      batch.clear();
      if (inserted.ok()) return inserted;
      // The memory accepted these instances once: the file changed under it.
      return absl::FailedPreconditionError(
          absl::StrCat("a stored instance is damaged (corrupt database?): ",
                       inserted.message()));
    };
    absl::StatusOr<storage::MemoryVersion> loaded =
        store_->LoadInstances([&](Instance instance) {
          batch.push_back(std::move(instance));
          return batch.size() < kLoadBatch ? absl::OkStatus() : insert_batch();
        });
    if (loaded.ok()) {
      if (absl::Status last = insert_batch(); !last.ok()) loaded = last;
    }
    memory_->EndBulkInsert();
    // The load's buffers were freed on the store's reader threads too: give
    // the pages their arenas kept back to the kernel (tens of MB at a
    // million instances).
    malloc_trim(0);
    status = loaded.status();
    if (status.ok()) {
      // Serve only once caught up with what the log holds now.
      pipeline_->version().Advance(*loaded);
      status = pipeline_->CatchUpAndWait();
    }
  }
  const auto millis = std::chrono::duration_cast<std::chrono::milliseconds>(
                          std::chrono::steady_clock::now() - start)
                          .count();
  if (status.ok()) {
    follower_ = std::make_unique<LogFollower>(*store_, *pipeline_,
                                              LogFollower::Options{});
    service_->MarkReady();
    server_->GetHealthCheckService()->SetServingStatus(true);
    server_->GetHealthCheckService()->SetServingStatus(kServiceName, true);
    absl::StatusOr<AuthState> auth = service_->authenticator().State();
    spdlog::info(
        "serving: {} instances in {} categories at memory version {}, loaded "
        "in {} ms ({}); descriptors: {} MB in RAM; auth {}",
        memory_->size(), memory_->Categories().size(),
        pipeline_->version().applied(), millis,
        DescribeRecognitionOptions(memory_->options()),
        memory_->DescriptorBytes() >> 20,
        auth.ok() ? DescribeAuthState(*auth)
                  : absl::StrCat("unknown: ", auth.status().message()));
  } else {
    spdlog::error("loading failed: {}", std::string(status.message()));
  }
  std::lock_guard lock(load_mutex_);
  load_status_ = status;
  loaded_.notify_all();
}

absl::Status ObjmemServer::WaitUntilLoaded() {
  std::unique_lock lock(load_mutex_);
  loaded_.wait(lock, [&] { return load_status_.has_value(); });
  return *load_status_;
}

void ObjmemServer::Shutdown(std::chrono::milliseconds grace) {
  if (shut_down_) return;
  shut_down_ = true;
  if (loader_.joinable()) loader_.join();
  // HTTP first: its calls go through the gRPC server.
  if (http_ != nullptr) http_->Stop();
  if (server_ != nullptr) {  // null when Start failed part-way
    server_->GetHealthCheckService()->Shutdown();
    server_->Shutdown(std::chrono::system_clock::now() + grace);
    server_->Wait();
  }
  if (follower_ != nullptr) follower_->Stop();
  sightings_.reset();  // writes what is pending
  review_.reset();     // offers what is pending
  if (pipeline_ == nullptr) return;
  pipeline_->Stop();
  if (absl::Status closed = store_->Close(); !closed.ok()) {
    spdlog::warn("closing the store at shutdown failed: {}",
                 std::string(closed.message()));
  }
  spdlog::info("shut down: {} instances stored", memory_->size());
}

ObjmemServer::~ObjmemServer() { Shutdown(std::chrono::milliseconds(0)); }

}  // namespace objmem::server
