// objmem-server: hosts one perceptual memory for many robots over gRPC.
//
// Exit codes: 0 after a graceful shutdown (SIGTERM or SIGINT), 1 when the
// server cannot start or its memory cannot be loaded, 2 for usage errors.
#include <pthread.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <thread>

#include "cli/recognition_flags.h"
#include "cli/scene_flags.h"
#include "cli/server_flag_names.h"
#include "cli/tracking_flags.h"
#include "objmem/loopback_address.h"
#include "recognition/build_info.h"
#include "server/auth.h"
#include "server/objmem_server.h"
#include "storage/migration.h"
#include "storage/storage.h"

namespace {

using objmem::RecognitionOptions;

struct Flags {
  objmem::server::ServerOptions server;
  int connect_timeout_seconds = 10;
  int max_catch_up_ms = 1000;
  int cache_ttl_seconds = 300;
  int session_idle_seconds = 60;
  int max_calls_in_flight = objmem::server::AdmissionOptions{}.max_in_flight;
  int recognition_slots =
      objmem::server::AdmissionOptions::ForThisMachine().recognition_slots;
  double max_calls_per_second = 0;
  int metrics_robots = objmem::server::AdmissionOptions{}.metrics_robots;
  int sighting_retention_hours =
      static_cast<int>(objmem::server::SightingOptions{}.retention.count());
  int audit_retention_days =
      static_cast<int>(objmem::server::AuditOptions{}.retention.count() / 24);
  int review_capacity = objmem::server::ReviewOptions{}.capacity;
  double review_samples_per_second =
      objmem::server::ReviewOptions{}.samples_per_second;
  int64_t max_database_mb = 0;
  int shutdown_grace_ms = 10'000;
  std::string log_level = "info";
  std::string port_file;
  std::string http_port_file;
  std::string auth = "auto";
};

// objmem-server token add|revoke|list: the memory's bearer tokens, edited in
// its database (a running server sees the change at its next call).
struct TokenCommand {
  objmem::storage::StorageLocation storage;
  std::string robot;
  std::string role = "teacher";
};

int RunTokenCommand(const std::string& verb, const TokenCommand& command,
                    const objmem::cli::ServerFlagNames& names) {
  namespace storage = objmem::storage;
  const auto fail = [&](const absl::Status& status) {
    std::cerr << "objmem-server token " << verb << ": "
              << absl::StatusCodeToString(status.code()) << ": "
              << names.Apply(status).message() << "\n";
    return 1;
  };
  // Opening the memory's storage creates the database and upgrades its schema.
  absl::StatusOr<storage::Storage> opened =
      storage::OpenStorage(command.storage);
  if (!opened.ok()) return fail(opened.status());
  storage::TokenStore* tokens = opened->tokens.get();
  if (verb == "add") {
    absl::StatusOr<objmem::server::Role> role =
        objmem::server::ParseRole(command.role);
    if (!role.ok()) return fail(role.status());
    absl::StatusOr<storage::NewToken> token =
        tokens->Add(command.robot, objmem::server::RoleName(*role), 0, {},
                    storage::LocalOperator());
    if (!token.ok()) return fail(token.status());
    std::cout << token->secret << "\n";
  } else if (verb == "revoke") {
    absl::StatusOr<int64_t> revoked =
        tokens->Revoke(command.robot, storage::LocalOperator());
    if (!revoked.ok()) return fail(revoked.status());
    std::cout << "revoked " << *revoked << " token(s) of " << command.robot
              << "\n";
  } else {
    absl::StatusOr<std::vector<storage::TokenRecord>> records = tokens->List();
    if (!records.ok()) return fail(records.status());
    for (const storage::TokenRecord& record : *records) {
      std::cout << record.robot_id << "\t" << record.role << "\t"
                << record.created_unix_micros << "\t"
                << record.last_used_unix_micros << "\t" << record.sha256_prefix
                << "\n";
    }
  }
  return 0;
}

// objmem-server migrate --from-data-dir DIR --database URI: an SQLite
// memory copied into an empty PostgreSQL database.
struct MigrateCommand {
  std::string from_data_dir;
  std::string database;
  int connect_timeout_seconds = 10;
};

int RunMigrateCommand(const MigrateCommand& command,
                      const objmem::cli::ServerFlagNames& names) {
  absl::StatusOr<objmem::storage::MigrationSummary> summary =
      objmem::storage::MigrateSqliteToPostgres(
          command.from_data_dir, command.database,
          std::chrono::seconds(command.connect_timeout_seconds));
  if (!summary.ok()) {
    std::cerr << "objmem-server migrate: "
              << absl::StatusCodeToString(summary.status().code()) << ": "
              << names.Apply(summary.status()).message() << "\n";
    return 1;
  }
  std::cout << "migrated " << summary->instances << " instances and "
            << summary->tokens << " tokens from " << summary->source << " to "
            << summary->target << " (configuration '"
            << summary->configuration.value_or("none")
            << "'); counts verified\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  objmem::server::TuneProcessForServing();
  Flags flags;
  objmem::server::ServerOptions& server = flags.server;
  CLI::App app{"objmem-server: the perceptual memory shared by many robots"};
  app.set_version_flag("--version",
                       "objmem-server " + objmem::BuildDescription());
  app.set_config("--config", "", "TOML or INI file with any of these flags");
  // The option fields the flags set, as the rooms below name them in errors.
  objmem::cli::ServerFlagNames names;
  app.add_option("--listen", server.listen, "host:port to listen on")
      ->capture_default_str();
  CLI::Option* data_dir =
      names
          .Field("storage.data_dir",
                 app.add_option("--data-dir", server.storage.data_dir,
                                "folder holding objmem.db and clouds.db "
                                "(SQLite, the default)"))
          ->capture_default_str();
  names
      .Field("storage.database",
             app.add_option(
                 "--database", server.storage.database,
                 "PostgreSQL URI postgresql://USER@HOST:PORT/DBNAME that "
                 "replicas share (password from the URI, PGPASSWORD or "
                 "~/.pgpass)"))
      ->excludes(data_dir);
  app.add_option("--advertise", server.advertise,
                 "HOST:PORT the other replicas reach this one at (default: "
                 "--listen's host and port)");
  app.add_option("--connect-timeout", flags.connect_timeout_seconds,
                 "seconds PostgreSQL may be silent (connecting, or owing "
                 "an answer) before a call fails Unavailable")
      ->capture_default_str()
      ->check(CLI::Range(1, 600));
  app.add_option("--max-catch-up-ms", flags.max_catch_up_ms,
                 "how long a read naming a newer min_memory_version waits "
                 "for this replica to apply it")
      ->capture_default_str()
      ->check(CLI::Range(0, 60'000));
  // The memory's configuration; without any of these flags, the stored one
  // (or, for a new memory, these defaults).
  objmem::cli::RecognitionFlags memory_flags(
      app, objmem::ServiceDefaultRecognitionOptions(),
      objmem::cli::RecognitionFlags::kAll);
  names.Field("redescribe",
              app.add_flag("--redescribe", server.redescribe,
                           "re-describe stored instances under a changed "
                           "configuration"));
  names
      .Field("max_points",
             app.add_option("--max-points", server.limits.max_points,
                            "points per cloud"))
      ->capture_default_str()
      ->check(CLI::Range(10, 10'000'000));
  app.add_option("--max-scene-points", server.limits.max_scene_points,
                 "points per RecognizeScene frame")
      ->capture_default_str()
      ->check(CLI::Range(10, 50'000'000));
  // RecognizeScene's defaults (a request's unset options take them).
  objmem::cli::SceneFlags scene_flags(app, server.limits.scene);
  // The tracking sessions' bounds, and their defaults.
  app.add_option("--max-sessions", server.limits.sessions.max_sessions,
                 "tracking sessions open at once")
      ->capture_default_str()
      ->check(CLI::Range(1, 100'000));
  app.add_option("--session-idle-seconds", flags.session_idle_seconds,
                 "a TrackFrame session no frame reached for this long ends")
      ->capture_default_str()
      ->check(CLI::Range(1, 86'400));
  app.add_option("--sighting-retention-hours", flags.sighting_retention_hours,
                 "a track's sighting (FindObjects) not renewed for this "
                 "long is removed")
      ->capture_default_str()
      ->check(CLI::Range(1, 8'760));
  app.add_option("--max-calls-in-flight", flags.max_calls_in_flight,
                 "one robot's calls in the server at once, running or "
                 "waiting their turn; more are refused RESOURCE_EXHAUSTED "
                 "with a retry push-back (0: no limit)")
      ->capture_default_str()
      ->check(CLI::Range(0, objmem::server::kMaxCallsInFlightLimit));
  app.add_option("--max-calls-per-second", flags.max_calls_per_second,
                 "one robot's calls a second, on average (a token bucket of "
                 "a second's worth; 0: no limit)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, objmem::server::kMaxCallsPerSecondLimit));
  app.add_option("--recognition-slots", flags.recognition_slots,
                 "calls describing or searching at once (Recognize, Teach "
                 "and Correct with a cloud, RecognizeScene, TrackFrame); the "
                 "rest wait their robot's turn, robots in turn (default "
                 "eight a core)")
      ->capture_default_str()
      ->check(CLI::Range(1, 4096));
  app.add_option("--metrics-robots", flags.metrics_robots,
                 "robots named in /metrics' per-robot counts, the busiest; "
                 "the rest are summed as robot=\"other\"")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  app.add_option("--audit-retention-days", flags.audit_retention_days,
                 "who changed the memory (ListAudit) is kept this long; 0 "
                 "keeps every record")
      ->capture_default_str()
      ->check(CLI::Range(0, 36'500));
  app.add_option("--review-capacity", flags.review_capacity,
                 "the fleet's least certain answers kept for review "
                 "(ListReview), the most useful; 0 keeps none")
      ->capture_default_str()
      ->check(CLI::Range(0, objmem::server::kMaxReviewCapacity));
  app.add_option("--review-samples-per-second", flags.review_samples_per_second,
                 "recognitions a second whose doubt is measured for the review "
                 "queue (five neighbours searched); the rest search their "
                 "top_k only")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e6));
  objmem::cli::TrackingFlags tracking_flags(app, server.limits.tracking);
  names
      .Field(
          "max_message_bytes",
          app.add_option("--max-message-bytes", server.limits.max_message_bytes,
                         "largest request accepted"))
      ->capture_default_str()
      ->check(CLI::Range(1024, 1 << 30));
  names
      .Field("storage.max_bytes",
             app.add_option("--max-database-mb", flags.max_database_mb,
                            "quota on objmem.db and clouds.db together, in "
                            "MB; writes beyond it fail "
                            "with RESOURCE_EXHAUSTED (0: the disk's size)"))
      ->capture_default_str()
      ->check(CLI::Range(int64_t{0}, int64_t{1} << 40));
  app.add_option("--recognition-cache-size", server.recognition_cache_size,
                 "recognitions kept for Correct by id")
      ->capture_default_str();
  app.add_option("--recognition-cache-ttl", flags.cache_ttl_seconds,
                 "seconds a recognition is kept")
      ->capture_default_str()
      ->check(CLI::Range(1, 86'400));
  app.add_option("--threads", server.max_threads,
                 "upper bound on gRPC threads (0: gRPC's default)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1024));
  names.Field(
      "http_listen",
      app.add_option("--http-listen", server.http_listen,
                     "HOST:PORT of the web console, the JSON API and "
                     "Prometheus /metrics (default: off; TLS and tokens as "
                     "for gRPC)"));
  names
      .Field("http_allowed_hosts",
             app.add_option("--http-allowed-hosts",
                            server.http_cross_site.allowed_hosts,
                            "NAME[:PORT],...: Host names the HTTP port "
                            "answers besides its listen address and "
                            "localhost (others get 421)"))
      ->delimiter(',');
  names.Field(
      "http_cors_origin",
      app.add_option("--http-cors-origin", server.http_cross_site.cors_origin,
                     "the one foreign origin (http(s)://HOST[:PORT]) "
                     "granted CORS; default: none"));
  app.add_option("--shutdown-grace-ms", flags.shutdown_grace_ms,
                 "how long in-flight calls may finish at shutdown")
      ->capture_default_str();
  app.add_option("--log-level", flags.log_level, "debug, info, warn or error")
      ->capture_default_str()
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  app.add_option("--port-file", flags.port_file,
                 "write the bound port here once listening (for port 0)");
  app.add_option("--http-port-file", flags.http_port_file,
                 "write the bound HTTP port here once listening (for "
                 "--http-listen HOST:0)");
  app.add_option("--auth", flags.auth,
                 "require bearer tokens: on, off, or auto (on unless "
                 "--listen is a loopback address; there, on once the memory "
                 "has any token)")
      ->capture_default_str()
      ->check(CLI::IsMember({"on", "off", "auto"}));
  names.Field(
      "admin_token_file",
      app.add_option("--admin-token-file", server.admin_token_file,
                     "when the memory has no token: make an admin token "
                     "(robot admin) and write it to this new file (0600), "
                     "the first token of a running service; ignored once "
                     "tokens exist"));
  names.Field("tls.cert", app.add_option("--tls-cert", server.tls.cert,
                                         "PEM certificate chain (TLS; "
                                         "plaintext is loopback only)"));
  names.Field("tls.key", app.add_option("--tls-key", server.tls.key,
                                        "PEM private key of --tls-cert"));
  names.Field("tls.client_ca",
              app.add_option("--tls-client-ca", server.tls.client_ca,
                             "PEM CA that must have signed every client's "
                             "certificate"));

  CLI::App* token =
      app.add_subcommand("token", "Add, revoke or list robots' bearer tokens");
  token->require_subcommand(1);
  auto command = std::make_shared<TokenCommand>();
  std::string token_verb;
  for (const char* verb : {"add", "revoke", "list"}) {
    CLI::App* sub = token->add_subcommand(
        verb, std::string(verb) == "add" ? "print a new token for a robot"
              : std::string(verb) == "revoke"
                  ? "revoke every token of a robot"
                  : "list tokens (never the secret)");
    CLI::Option* sub_data_dir =
        sub->add_option("--data-dir", command->storage.data_dir,
                        "folder holding objmem.db and clouds.db")
            ->capture_default_str();
    sub->add_option("--database", command->storage.database,
                    "PostgreSQL URI of a shared memory")
        ->excludes(sub_data_dir);
    if (std::string(verb) != "list") {
      sub->add_option("--robot", command->robot, "the robot's id")->required();
    }
    if (std::string(verb) == "add") {
      sub->add_option("--role", command->role, "reader, teacher or admin")
          ->capture_default_str();
    }
    sub->callback([&token_verb, verb] { token_verb = verb; });
  }
  auto migrate = std::make_shared<MigrateCommand>();
  CLI::App* migrate_app = app.add_subcommand(
      "migrate", "Copy an SQLite memory into an empty PostgreSQL database");
  migrate_app
      ->add_option("--from-data-dir", migrate->from_data_dir,
                   "folder holding the SQLite memory")
      ->required();
  names.Field("from_data_dir", migrate_app->get_option("--from-data-dir"));
  migrate_app
      ->add_option("--database", migrate->database,
                   "PostgreSQL URI of the empty target database")
      ->required();
  migrate_app
      ->add_option("--connect-timeout", migrate->connect_timeout_seconds,
                   "seconds PostgreSQL may be silent (connecting, or owing "
                   "an answer) before a call fails Unavailable")
      ->capture_default_str()
      ->check(CLI::Range(1, 600));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  if (!token_verb.empty()) return RunTokenCommand(token_verb, *command, names);
  if (migrate_app->parsed()) return RunMigrateCommand(*migrate, names);

  auto logger = spdlog::stderr_color_mt("objmem");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e%z %l %v");
  spdlog::set_level(spdlog::level::from_str(flags.log_level));
  server.recognition_cache_ttl = std::chrono::seconds(flags.cache_ttl_seconds);
  server.storage.max_bytes = flags.max_database_mb << 20;
  server.storage.connect_timeout =
      std::chrono::seconds(flags.connect_timeout_seconds);
  server.limits.max_catch_up = std::chrono::milliseconds(flags.max_catch_up_ms);
  if (flags.auth == "off") {
    server.auth = objmem::server::AuthMode::kOff;
  } else if (flags.auth == "on" || !objmem::IsLoopbackAddress(server.listen)) {
    server.auth = objmem::server::AuthMode::kOn;
  } else {
    server.auth = objmem::server::AuthMode::kOnceAnyToken;
  }
  absl::StatusOr<objmem::SceneOptions> scene = scene_flags.Options();
  if (!scene.ok()) {
    spdlog::error("{}", std::string(scene.status().message()));
    return 2;
  }
  server.limits.scene = *scene;
  absl::StatusOr<objmem::TrackerOptions> tracking = tracking_flags.Options();
  if (!tracking.ok()) {
    spdlog::error("{}", std::string(tracking.status().message()));
    return 2;
  }
  server.limits.tracking = *tracking;
  server.limits.sessions.idle_timeout =
      std::chrono::seconds(flags.session_idle_seconds);
  server.sightings.retention =
      std::chrono::hours(flags.sighting_retention_hours);
  server.audit.retention = std::chrono::hours(24 * flags.audit_retention_days);
  server.review.capacity = flags.review_capacity;
  server.review.samples_per_second = flags.review_samples_per_second;
  server.limits.admission.max_in_flight = flags.max_calls_in_flight;
  server.limits.admission.max_rate = flags.max_calls_per_second;
  server.limits.admission.metrics_robots = flags.metrics_robots;
  server.limits.admission.recognition_slots = flags.recognition_slots;
  if (memory_flags.AnyGiven()) {
    absl::StatusOr<RecognitionOptions> memory = memory_flags.Options();
    if (!memory.ok()) {
      spdlog::error("{}", std::string(memory.status().message()));
      return 2;
    }
    server.recognition = *memory;
  }

  // Signals are taken by sigwait below, never by an arbitrary thread.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGUSR1);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  absl::StatusOr<std::unique_ptr<objmem::server::ObjmemServer>> running =
      objmem::server::ObjmemServer::Start(server);
  if (!running.ok()) {
    spdlog::error("cannot start: {}",
                  std::string(names.Apply(running.status()).message()));
    return 1;
  }
  // The HTTP port first: a script waits for the gRPC port's file, then
  // reads both.
  if (!flags.http_port_file.empty()) {
    std::ofstream(flags.http_port_file) << (*running)->http_port() << "\n";
  }
  if (!flags.port_file.empty()) {
    std::ofstream(flags.port_file) << (*running)->port() << "\n";
  }
  absl::Status loaded;
  std::thread watcher([&] {
    loaded = (*running)->WaitUntilLoaded();
    if (!loaded.ok()) kill(getpid(), SIGUSR1);
  });
  int signal = 0;
  sigwait(&signals, &signal);
  spdlog::info("{}: shutting down",
               signal == SIGUSR1 ? "load failed" : strsignal(signal));
  (*running)->Shutdown(std::chrono::milliseconds(flags.shutdown_grace_ms));
  watcher.join();
  return loaded.ok() ? 0 : 1;
}
