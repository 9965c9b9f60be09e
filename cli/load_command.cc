#include "cli/load_command.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <thread>

#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "cli/credential_options.h"
#include "client/memory_client.h"
#include "cloud_io/cloud_io.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "objmem/cloud_proto.h"
#include "objmem/loopback_address.h"
#include "objmem/status_conversion.h"

namespace objmem::cli {
namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

enum class Kind { kRecognize, kTeach, kCorrect, kHealth, kStream, kDelete };
constexpr const char* kKindNames[] = {"recognize", "teach",  "correct",
                                      "health",    "stream", "delete"};

struct LoadArguments {
  std::string server{kDefaultServerAddress};
  int robots = 8;
  double duration = 10;
  int64_t requests = 0;
  double rate = 0;
  std::string mix = "recognize=1";
  std::string dataset;
  std::optional<int> top_k;  // unset: the server's default
  uint32_t seed = 1;
  std::string csv;
  bool json = false;
  double noise = 0;  // metres, added to taught and corrected clouds
  std::string token;
  std::string tls_ca_pem;
  // Every robot of the run sends one robot id (and token): one robot with
  // `robots` calls in flight.
  bool as_one_robot = false;
  // Beside the robots, this many closed-loop callers of one robot id
  // ("flood"), recognizing: a busy robot, whose figures are reported apart.
  int flood = 0;
};

// A dataset view as the requests that carry it, built once so a robot's
// loop spends its time on the call, not on copying clouds.
struct View {
  v1::RecognizeRequest recognize;
  v1::TeachRequest teach;
};

struct Sample {
  Kind kind;
  int code;
  double micros;
  double start_seconds;  // when the timed call began, from the run's start
  bool flood;            // a call of the --flood robot
};

// A unary call's status, and the wait a refusal asked for before the next
// (grpc-retry-pushback-ms, as gRPC's retry policy reads it).
template <typename Method, typename Request, typename Response>
grpc::Status Call(client::MemoryClient& client, Method method,
                  const Request& request, Response& response,
                  std::chrono::milliseconds& pushback) {
  std::unique_ptr<grpc::ClientContext> context = client.NewContext();
  grpc::Status status =
      (client.stub().*method)(context.get(), request, &response);
  pushback = std::chrono::milliseconds(0);
  if (status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED) {
    if (std::optional<std::chrono::milliseconds> wait = RetryPushback(
            FromGrpcStatus(status, context->GetServerTrailingMetadata()))) {
      pushback = *wait;
    }
  }
  return status;
}

// Parses "recognize=8,teach=1"; weights are non-negative integers.
absl::StatusOr<std::vector<std::pair<Kind, int>>> ParseMix(
    const std::string& mix) {
  std::vector<std::pair<Kind, int>> weights;
  for (absl::string_view part : absl::StrSplit(mix, ',', absl::SkipEmpty())) {
    const std::pair<std::string, std::string> kv =
        absl::StrSplit(part, absl::MaxSplits('=', 1));
    int weight = 0;
    if (!absl::SimpleAtoi(kv.second, &weight) || weight < 0) {
      return absl::InvalidArgumentError("--mix weight of '" + kv.first +
                                        "' must be a whole number >= 0");
    }
    const auto* name =
        std::find(std::begin(kKindNames), std::end(kKindNames), kv.first);
    if (name == std::end(kKindNames)) {
      return absl::InvalidArgumentError(
          "--mix kind '" + kv.first +
          "' is unknown; expected recognize, teach, correct, delete, stream "
          "or health");
    }
    weights.emplace_back(static_cast<Kind>(name - std::begin(kKindNames)),
                         weight);
  }
  int total = 0;
  for (const auto& w : weights) total += w.second;
  if (total == 0)
    return absl::InvalidArgumentError("--mix has no positive weight");
  return weights;
}

absl::StatusOr<std::vector<View>> LoadDataset(const std::string& dir) {
  namespace fs = std::filesystem;
  std::vector<View> views;
  std::error_code error;
  std::vector<fs::path> files;
  for (const fs::directory_entry& e :
       fs::recursive_directory_iterator(dir, error)) {
    const std::string extension = e.path().extension().string();
    if (e.is_regular_file() && (extension == ".pcd" || extension == ".ply")) {
      files.push_back(e.path());
    }
  }
  if (error) return absl::NotFoundError(dir + ": " + error.message());
  std::sort(files.begin(), files.end());
  for (const fs::path& file : files) {
    absl::StatusOr<PointCloud> cloud = LoadPointCloudFile(file.string());
    if (!cloud.ok()) return cloud.status();
    View view;
    *view.recognize.mutable_cloud() = CloudToProto(*cloud);
    view.teach.set_label(file.parent_path().filename().string());
    *view.teach.mutable_cloud() = view.recognize.cloud();
    views.push_back(std::move(view));
  }
  if (views.empty())
    return absl::NotFoundError(dir + ": no .pcd or .ply files");
  return views;
}

// Sensor noise: N(0, sigma) metres on every coordinate, so that taught
// views differ from each other as a real robot's do.
void Jitter(double sigma, std::mt19937& rng, v1::PointCloud& cloud) {
  std::normal_distribution<float> noise(0.0f, static_cast<float>(sigma));
  for (int i = 0; i < cloud.xyz_size(); ++i) {
    cloud.set_xyz(i, cloud.xyz(i) + noise(rng));
  }
}

double Percentile(std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0;
  const size_t index = std::min(
      sorted.size() - 1, static_cast<size_t>(p * (sorted.size() - 1) + 0.5));
  return sorted[index];
}

// The figures of one population's calls: rates over `elapsed` and
// latencies, of the calls that succeeded and of every answered one (the
// server answered with any code, refusals included: a run of refused
// requests measures what parsing and refusing cost; UNAVAILABLE and
// DEADLINE_EXCEEDED are no answer).
json Figures(const std::vector<const Sample*>& samples, double elapsed) {
  std::vector<double> latencies;
  std::vector<double> answered;
  std::map<std::string, int64_t> errors;
  std::map<std::string, int64_t> by_kind;
  for (const Sample* s : samples) {
    ++by_kind[kKindNames[static_cast<int>(s->kind)]];
    const auto code = static_cast<absl::StatusCode>(s->code);
    if (code == absl::StatusCode::kOk) {
      latencies.push_back(s->micros / 1000);
    } else {
      ++errors[absl::StatusCodeToString(code)];
    }
    if (code != absl::StatusCode::kUnavailable &&
        code != absl::StatusCode::kDeadlineExceeded) {
      answered.push_back(s->micros / 1000);
    }
  }
  std::sort(latencies.begin(), latencies.end());
  std::sort(answered.begin(), answered.end());
  return {{"throughput", latencies.size() / elapsed},
          {"answered_per_s", answered.size() / elapsed},
          {"answered_p50_ms", Percentile(answered, 0.50)},
          {"answered_p99_ms", Percentile(answered, 0.99)},
          {"requests", samples.size()},
          {"p50_ms", Percentile(latencies, 0.50)},
          {"p90_ms", Percentile(latencies, 0.90)},
          {"p99_ms", Percentile(latencies, 0.99)},
          {"max_ms", latencies.empty() ? 0.0 : latencies.back()},
          {"errors", errors},
          {"by_kind", by_kind}};
}

int RunLoad(const LoadArguments& args) {
  if (!IsLoopbackAddress(args.server)) {
    std::cerr << "objmem load: --server " << args.server
              << " is not a loopback address (127.0.0.0/8, [::1] or "
                 "localhost); the load generator only loads a local server\n";
    return 2;
  }
  absl::StatusOr<std::vector<std::pair<Kind, int>>> mix = ParseMix(args.mix);
  if (!mix.ok()) {
    std::cerr << "objmem load: " << mix.status().message() << "\n";
    return 2;
  }
  if (args.dataset.empty() &&
      std::any_of(mix->begin(), mix->end(), [](auto& w) {
        return w.first != Kind::kHealth && w.second > 0;
      })) {
    std::cerr
        << "objmem load: --dataset is required for recognize/teach/correct\n";
    return 2;
  }
  std::vector<View> views;
  if (!args.dataset.empty()) {
    absl::StatusOr<std::vector<View>> loaded = LoadDataset(args.dataset);
    if (!loaded.ok()) {
      std::cerr << "objmem load: " << loaded.status().message() << "\n";
      return 1;
    }
    views = *std::move(loaded);
    if (args.top_k) {
      for (View& view : views) view.recognize.set_top_k(*args.top_k);
    }
  }
  std::vector<int> weights;
  for (const auto& w : *mix) weights.push_back(w.second);
  const client::ClientCredentials credentials =
      Credentials(args.token, args.tls_ca_pem);

  const Clock::time_point start = Clock::now();
  const Clock::time_point end =
      start +
      std::chrono::microseconds(static_cast<int64_t>(args.duration * 1e6));
  std::atomic<int64_t> issued{0}, completed{0};
  std::mutex samples_mutex;
  std::vector<Sample> samples;
  std::vector<std::thread> robots;
  for (int r = 0; r < args.robots + args.flood; ++r) {
    robots.emplace_back([&, r] {
      const bool flood = r >= args.robots;
      const std::string robot_id =
          flood ? "flood"
                : (args.as_one_robot ? "load" : "load-" + std::to_string(r));
      client::MemoryClient client(args.server, robot_id,
                                  std::chrono::seconds(30), credentials);
      auto health = grpc::health::v1::Health::NewStub(client.channel());
      std::mt19937 rng(args.seed * 1000003u + static_cast<uint32_t>(r));
      std::discrete_distribution<int> pick_kind(weights.begin(), weights.end());
      std::uniform_int_distribution<size_t> pick_view(
          0, views.empty() ? 0 : views.size() - 1);
      // Open loop: this robot's share of the rate, on a fixed schedule;
      // latency counts from the scheduled time (no coordinated omission).
      const double interval_us =
          args.rate > 0 && !flood ? 1e6 * args.robots / args.rate : 0;
      Clock::time_point next =
          start + std::chrono::microseconds(
                      static_cast<int64_t>(interval_us * r / args.robots));
      // One RecognizeStream per robot, opened by its first "stream" request;
      // each such request is one message on it.
      std::unique_ptr<grpc::ClientContext> stream_context;
      std::unique_ptr<grpc::ClientReaderWriter<v1::RecognizeRequest,
                                               v1::RecognizeStreamResponse>>
          stream;
      std::vector<Sample> mine;
      // What this robot stored, oldest first: "delete" removes from here,
      // so a mix can keep the memory's size steady.
      std::deque<int64_t> stored;
      std::chrono::milliseconds pushback(0);
      while (Clock::now() < end) {
        if (args.requests > 0 && issued++ >= args.requests) break;
        // A refusal's push-back is waited out, as a retry policy would.
        if (pushback.count() > 0) {
          std::this_thread::sleep_until(std::min(end, Clock::now() + pushback));
          pushback = std::chrono::milliseconds(0);
        }
        if (interval_us > 0) {
          std::this_thread::sleep_until(next);
          if (next >= end) break;
        }
        const Clock::time_point scheduled =
            interval_us > 0 ? next : Clock::now();
        next += std::chrono::microseconds(static_cast<int64_t>(interval_us));
        Kind kind = flood ? Kind::kRecognize : (*mix)[pick_kind(rng)].first;
        grpc::Status status;
        Clock::time_point began = scheduled;
        if (kind == Kind::kStream) {
          if (!stream) {
            stream_context = client.NewContext();  // robot id, token
            stream_context->set_deadline(std::chrono::system_clock::now() +
                                         std::chrono::seconds(60) +
                                         (end - Clock::now()));
            stream = client.stub().RecognizeStream(stream_context.get());
          }
          v1::RecognizeStreamResponse response;
          status =
              stream->Write(views[pick_view(rng)].recognize) &&
                      stream->Read(&response)
                  ? grpc::Status(static_cast<grpc::StatusCode>(response.code()),
                                 response.message())
                  : grpc::Status(grpc::StatusCode::UNAVAILABLE, "stream broke");
        } else if (kind == Kind::kHealth) {
          grpc::ClientContext context;
          grpc::health::v1::HealthCheckRequest request;
          grpc::health::v1::HealthCheckResponse response;
          status = health->Check(&context, request, &response);
        } else if (kind == Kind::kDelete && !stored.empty()) {
          v1::DeleteInstanceRequest request;
          request.set_instance_id(stored.front());
          stored.pop_front();
          v1::DeleteInstanceResponse response;
          status = Call(client, &v1::PerceptualMemory::Stub::DeleteInstance,
                        request, response, pushback);
        } else {
          // A delete with nothing to delete yet teaches instead.
          const View& view = views[pick_view(rng)];
          if (kind == Kind::kDelete) kind = Kind::kTeach;
          if (kind == Kind::kTeach) {
            v1::TeachResponse response;
            if (args.noise > 0) {
              v1::TeachRequest jittered = view.teach;
              Jitter(args.noise, rng, *jittered.mutable_cloud());
              if (interval_us == 0) began = Clock::now();  // closed loop
              status = Call(client, &v1::PerceptualMemory::Stub::Teach,
                            jittered, response, pushback);
            } else {
              status = Call(client, &v1::PerceptualMemory::Stub::Teach,
                            view.teach, response, pushback);
            }
            if (status.ok()) stored.push_back(response.instance_id());
          } else {
            v1::RecognizeResponse response;
            status = Call(client, &v1::PerceptualMemory::Stub::Recognize,
                          view.recognize, response, pushback);
            if (kind == Kind::kCorrect && status.ok()) {
              // The correction itself is what is timed.
              began = Clock::now();
              v1::CorrectRequest correct;
              correct.set_label(view.teach.label());
              correct.set_recognition_id(response.recognition_id());
              v1::CorrectResponse corrected;
              status = Call(client, &v1::PerceptualMemory::Stub::Correct,
                            correct, corrected, pushback);
              if (status.ok()) stored.push_back(corrected.instance_id());
            }
          }
        }
        const double micros =
            std::chrono::duration<double, std::micro>(Clock::now() - began)
                .count();
        mine.push_back({kind, static_cast<int>(status.error_code()), micros,
                        std::chrono::duration<double>(began - start).count(),
                        flood});
        ++completed;
      }
      if (stream) {
        stream->WritesDone();
        (void)stream->Finish();
      }
      std::lock_guard lock(samples_mutex);
      samples.insert(samples.end(), mine.begin(), mine.end());
    });
  }
  std::atomic<bool> done{false};
  std::thread progress([&] {
    while (!done) {
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
      const double elapsed =
          std::chrono::duration<double>(Clock::now() - start).count();
      std::fprintf(stderr, "\r%6.1f s  %8lld requests  %8.0f req/s", elapsed,
                   static_cast<long long>(completed.load()),
                   elapsed > 0 ? completed / elapsed : 0.0);
    }
    std::fprintf(stderr, "\n");
  });
  for (std::thread& t : robots) t.join();
  const double elapsed =
      std::chrono::duration<double>(Clock::now() - start).count();
  done = true;
  progress.join();

  std::vector<const Sample*> mine, flooding;
  for (const Sample& s : samples) (s.flood ? flooding : mine).push_back(&s);
  json out = Figures(mine, elapsed);
  out["seconds"] = elapsed;
  out["robots"] = args.robots;
  if (args.flood > 0) {
    out["flood"] = Figures(flooding, elapsed);
    out["flood"]["callers"] = args.flood;
  }
  const double throughput = out["throughput"];
  const std::map<std::string, int64_t> errors = out["errors"];
  if (!args.csv.empty()) {
    std::ofstream csv(args.csv);
    csv << "kind,code,latency_ms,start_s\n";
    for (const Sample& s : samples) {
      csv << kKindNames[static_cast<int>(s.kind)] << "," << s.code << ","
          << s.micros / 1000 << "," << s.start_seconds << "\n";
    }
  }
  if (args.json) {
    std::cout << out.dump() << "\n";
  } else {
    std::printf("%-12s %10s %10s %9s %9s %9s %9s %8s\n", "robots", "req/s",
                "answered/s", "p50 ms", "p90 ms", "p99 ms", "max ms", "errors");
    int64_t error_count = 0;
    for (const auto& [code, n] : errors) error_count += n;
    std::printf("%-12d %10.1f %10.1f %9.3f %9.3f %9.3f %9.3f %8lld\n",
                args.robots, throughput, out["answered_per_s"].get<double>(),
                out["p50_ms"].get<double>(), out["p90_ms"].get<double>(),
                out["p99_ms"].get<double>(), out["max_ms"].get<double>(),
                static_cast<long long>(error_count));
    for (const auto& [code, n] : errors) {
      std::printf("  %s: %lld\n", code.c_str(), static_cast<long long>(n));
    }
  }
  return 0;
}

}  // namespace

void AddLoadCommand(CLI::App& app, std::function<int()>& run) {
  auto args = std::make_shared<LoadArguments>();
  CLI::App* cmd =
      app.add_subcommand("load", "Load-test a server (loopback use)");
  cmd->add_option("--server", args->server, "objmem-server address")
      ->capture_default_str();
  cmd->add_option("--robots", args->robots,
                  "simulated robots, each its own channel")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--duration", args->duration,
                  "seconds (the run always stops)")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 86'400.0));
  cmd->add_option("--requests", args->requests,
                  "stop after this many (0: no cap)")
      ->capture_default_str();
  cmd->add_option("--rate", args->rate, "total requests/s (0: closed loop)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e7));
  cmd->add_option("--mix", args->mix,
                  "weights, e.g. recognize=8,teach=1,correct=1,delete=2 "
                  "(delete: the oldest instance this robot stored)")
      ->capture_default_str();
  cmd->add_option("--dataset", args->dataset,
                  "folder of .pcd/.ply views (subfolder = label)");
  cmd->add_option("--top-k", args->top_k,
                  "neighbours per recognize (unset: the server's default)");
  cmd->add_option("--seed", args->seed, "seed of the request mix")
      ->capture_default_str();
  cmd->add_option("--csv", args->csv,
                  "write every request's kind, code, latency and start (s)");
  cmd->add_option("--noise", args->noise,
                  "sensor noise (metres, Gaussian) added to every taught "
                  "cloud, so taught views are distinct")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.1));
  cmd->add_flag("--as-one-robot", args->as_one_robot,
                "every simulated robot sends one robot id (and token): one "
                "robot with --robots calls in flight");
  cmd->add_option("--flood", args->flood,
                  "beside the robots, this many closed-loop recognitions of "
                  "one robot id (\"flood\"), reported apart (\"flood\" in "
                  "--json)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1024));
  cmd->add_flag("--json", args->json, "one JSON object");
  AddCredentialOptions(*cmd, args->token, args->tls_ca_pem);
  cmd->callback([args, &run] { run = [args] { return RunLoad(*args); }; });
}

}  // namespace objmem::cli
