#ifndef OBJMEM_SERVER_OBJMEM_SERVER_H_
#define OBJMEM_SERVER_OBJMEM_SERVER_H_

// The server room: objmem-server's gRPC service, a thin adapter over the
// memory and storage (admission and auth, proto conversions; statuses
// become gRPC's through the proto room's ToGrpcStatus, the one mapping), and
// the machinery around it (write pipeline, applied version, recognition
// batcher and cache, tracking sessions and their sightings, the audit
// trail's retention, the review queue's collector, executors, metrics), with
// the HTTP front door beside it. It may use the memory, scene, tracking,
// storage, http and proto rooms. Its threads: docs/ARCHITECTURE.md, "Threads".

#include <grpcpp/server.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "absl/status/statusor.h"
#include "http/cross_site_guard.h"
#include "http/http_gateway.h"
#include "memory/perceptual_memory.h"
#include "objmem/loopback_address.h"
#include "objmem/transport_security.h"
#include "recognition/recognition_options.h"
#include "server/audit_keeper.h"
#include "server/correct_forwarder.h"
#include "server/log_follower.h"
#include "server/perceptual_memory_service.h"
#include "server/recognition_cache.h"
#include "server/review_collector.h"
#include "server/sighting_recorder.h"
#include "server/write_pipeline.h"
#include "storage/memory_store.h"
#include "storage/storage.h"
#include "storage/token_store.h"

namespace objmem::server {

struct ServerOptions {
  // host:port; port 0 lets the OS choose (see ObjmemServer::port()).
  std::string listen{kDefaultServerAddress};
  // SQLite's folder (the default) or a PostgreSQL URI that replicas share.
  // With SQLite's max_bytes, writes beyond it fail with RESOURCE_EXHAUSTED
  // while recognition goes on.
  storage::StorageLocation storage;
  // The memory's configuration. nullopt: the one stored in the database, or
  // ServiceDefaultRecognitionOptions() for a new database.
  std::optional<RecognitionOptions> recognition;
  // Re-describe every stored instance when `recognition` differs from the
  // stored configuration (otherwise that is refused).
  bool redescribe = false;
  // HOST:PORT at which the other replicas reach this one (to forward a
  // Correct by one of this replica's recognition ids); empty: `listen`'s
  // host (this machine's name for a wildcard) and the bound port.
  std::string advertise;
  ServiceLimits limits;
  // How long the tracks' sightings are kept, and how often written.
  SightingOptions sightings;
  // How long the audit trail keeps who changed what.
  AuditOptions audit;
  // How many answers the review queue keeps.
  ReviewOptions review;
  size_t recognition_cache_size = 1000;
  std::chrono::seconds recognition_cache_ttl{300};
  // Upper bound on gRPC's threads; 0 keeps gRPC's default.
  int max_threads = 0;
  // HOST:PORT of the HTTP front door (console, JSON API, /metrics), with
  // the same TLS and tokens as gRPC; empty: off.
  std::string http_listen;
  // The Host names and the CORS origin the HTTP front door accepts
  // (http::CrossSiteGuard).
  http::CrossSiteOptions http_cross_site;
  // When a call needs a bearer token of a role that allows it (see
  // storage::TokenStore); the robot id then comes from the token.
  AuthMode auth = AuthMode::kOnceAnyToken;
  // When set and the memory has no token: an admin token for robot
  // "admin" is made at start and its secret written here (a new file, mode
  // 0600), the one-time way to the first token of a running service.
  std::string admin_token_file;
  // TLS for both ports (LoadTransportSecurity checks it once): without a
  // certificate they speak plaintext, which is refused unless `listen` and
  // `http_listen` are loopback addresses.
  TlsFiles tls;
};

// Tunes the process for serving, in two ways.
//
// glibc's malloc hands freed memory back to the system as soon as the top
// of an arena holds more than its trim threshold (128 KiB at first, raised
// as large blocks are freed), and maps each block above its mmap threshold
// on its own. A server that receives a cloud, copies it and frees it many
// times a second then faults the same pages in again for every request: 5 %
// of a served Recognize's CPU (BENCHMARKS.md, "glibc's malloc not
// trimming"), and with a VGA frame's 4.6 MB copies (the parsed request, the
// scene, PCL's cloud) mapped afresh each frame, 40 % of a tracked stream's
// time (BENCHMARKS.md, "a frame's pages kept"). Fixed thresholds keep up to
// 64 MiB free at each arena's top and map only blocks of 32 MiB and more
// (the most M_MMAP_THRESHOLD takes on 64-bit), so what stays resident is
// bounded by each arena's peak of live blocks. An operator's own
// GLIBC_TUNABLES for malloc are kept.
//
// Debian builds Abseil without NDEBUG, so every absl::Mutex (gRPC's locks)
// checks for lock-order cycles on each Lock and Unlock, in one graph behind
// one process-wide spin lock: 5 % of a served Recognize's CPU, on every
// thread (BENCHMARKS.md, "Abseil's deadlock detection"). The check is for
// developing Abseil's callers, not for serving, and is turned off.
//
// Process-wide: the process's owner calls it once at start, before its
// threads (objmem-server's main; the benchmarks' in-process server, so that
// they measure what runs).
void TuneProcessForServing();

// One objmem-server replica: the store, the in-RAM memory, the write
// pipeline, the log follower and the gRPC server with health checking and
// reflection. Start() returns once the port listens; the memory then loads
// in the background and catches up with the store's change log, with health
// NOT_SERVING until both are done. The follower then keeps applying what
// other replicas commit: woken by the store (LISTEN/NOTIFY), and polling
// every second in case a wake-up was lost.
class ObjmemServer {
 public:
  // FailedPrecondition when the database's configuration differs from
  // options.recognition (and redescribe is off), the database is corrupt or
  // read-only, or plaintext is asked for beyond loopback; InvalidArgument
  // for bad options or unreadable TLS files; Unavailable when the port
  // cannot be bound.
  static absl::StatusOr<std::unique_ptr<ObjmemServer>> Start(
      const ServerOptions& options);
  ~ObjmemServer();
  ObjmemServer(const ObjmemServer&) = delete;
  ObjmemServer& operator=(const ObjmemServer&) = delete;

  int port() const { return port_; }
  // The HTTP front door's port, or 0 when it is off.
  int http_port() const { return http_ ? http_->port() : 0; }
  // A channel to this server's gRPC service without the network (the HTTP
  // front door's; the HTTP fuzzer's).
  std::shared_ptr<grpc::Channel> InProcessChannel() const;
  const RecognitionOptions& recognition() const { return memory_->options(); }

  // Blocks until loading has finished (OK) or failed (its error).
  absl::Status WaitUntilLoaded();

  // Graceful shutdown: stop accepting calls, let in-flight calls finish
  // within `grace` (then cancel them), commit queued writes, checkpoint the
  // WAL.
  void Shutdown(std::chrono::milliseconds grace);

 private:
  ObjmemServer() = default;
  absl::Status StartHttp(const ServerOptions& options);
  void Load(bool redescribe);

  std::unique_ptr<storage::MemoryStore> store_;
  std::unique_ptr<storage::TokenStore> tokens_;  // with auth only
  std::unique_ptr<PerceptualMemory> memory_;
  std::unique_ptr<RecognitionCache> cache_;
  std::unique_ptr<ServerMetrics> metrics_;
  std::unique_ptr<WritePipeline> pipeline_;
  std::unique_ptr<CorrectForwarder> forwarder_;
  std::unique_ptr<storage::SightingStore> sighting_store_;
  std::unique_ptr<SightingRecorder> sightings_;
  std::unique_ptr<storage::AuditTrail> audit_trail_;
  std::unique_ptr<AuditKeeper> audit_;
  std::unique_ptr<storage::ReviewQueue> review_queue_;
  std::unique_ptr<ReviewCollector> review_;
  std::unique_ptr<PerceptualMemoryService> service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<http::HttpGateway> http_;
  int port_ = 0;

  std::string replica_id_;
  std::thread loader_;
  std::unique_ptr<LogFollower> follower_;  // once loaded
  std::mutex load_mutex_;
  std::condition_variable loaded_;
  std::optional<absl::Status> load_status_;
  bool shut_down_ = false;
};

}  // namespace objmem::server

#endif  // OBJMEM_SERVER_OBJMEM_SERVER_H_
