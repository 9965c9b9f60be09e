#include "cli/evaluate_command.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>

#include "cli/credential_options.h"
#include "cli/evaluation_fields.h"
#include "cli/lighting_evaluation_command.h"
#include "cli/offline_evaluation_command.h"
#include "cli/plot_script.h"
#include "cli/recognition_flags.h"
#include "cli/review_evaluation_command.h"
#include "cli/scene_evaluation_command.h"
#include "cli/tracking_evaluation_command.h"
#include "client/memory_client.h"
#include "cloud_io/cloud_io.h"
#include "evaluation/evaluation_dataset.h"
#include "evaluation/memory_server_agent.h"
#include "evaluation/perceptual_memory_agent.h"
#include "evaluation/simulated_teacher.h"
#include "evaluation/view_descriptions.h"
#include "memory/worker_pool.h"
#include "recognition/cloud_validation.h"

namespace objmem::cli {
namespace {

using nlohmann::json;

struct OpenEndedArguments {
  std::string dataset;
  std::string server;
  std::string robot = "simulated-teacher";
  std::string token;
  std::string tls_ca_pem;
  // The service's defaults; colour spaces and weights may be swept.
  std::unique_ptr<RecognitionFlags> recognition;
  double camera_noise = 0;
  float threshold = 0.8f;
  int runs = 10;
  uint64_t seed = 1;
  std::string plots;
  bool json = false;
};

struct Summary {
  double mean = 0, std = 0;
};

// Mean and population standard deviation (as numpy's default).
Summary Summarize(const std::vector<double>& values) {
  Summary s;
  for (double v : values) s.mean += v;
  s.mean /= values.size();
  for (double v : values) s.std += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(s.std / values.size());
  return s;
}

json ExperimentJson(const Experiment& e) {
  json categories = json::array();
  for (const CategoryRecord& c : e.categories) {
    categories.push_back({{"name", c.name},
                          {"stored", c.stored},
                          {"asks", c.asks},
                          {"correct", c.correct}});
  }
  return {{"seed", e.seed},
          {"nlc", e.nlc},
          {"qci", e.qci},
          {"aic", e.aic},
          {"gca", e.gca},
          {"apa", e.apa},
          {"stop", std::string(StopReasonName(e.stop))},
          {"categories", categories},
          {"protocol_accuracy", e.protocol_accuracy},
          {"gca_by_categories", e.gca_by_categories}};
}

json ResultJson(const RecognitionOptions& options,
                const std::vector<Experiment>& experiments) {
  json out = ColorFields(options);
  out["configuration"] = DescribeRecognitionOptions(options);
  const auto metric = [&](auto get) {
    std::vector<double> values;
    for (const Experiment& e : experiments) values.push_back(get(e));
    const Summary s = Summarize(values);
    return json{{"mean", s.mean}, {"std", s.std}};
  };
  out["nlc"] = metric([](const Experiment& e) { return e.nlc; });
  out["qci"] = metric([](const Experiment& e) { return e.qci; });
  out["aic"] = metric([](const Experiment& e) { return e.aic; });
  out["gca"] = metric([](const Experiment& e) { return e.gca; });
  out["apa"] = metric([](const Experiment& e) { return e.apa; });
  int lack_of_data = 0;
  json list = json::array();
  for (const Experiment& e : experiments) {
    lack_of_data += e.stop == StopReason::kLackOfData;
    list.push_back(ExperimentJson(e));
  }
  out["stopped_by_lack_of_data"] = lack_of_data;
  out["experiments"] = list;
  return out;
}

int RunOpenEnded(const OpenEndedArguments& args) {
  const auto usage = [](const absl::Status& status) {
    std::cerr << "objmem-lab evaluate open-ended: " << status.message() << "\n";
    return 2;
  };
  absl::StatusOr<std::vector<RecognitionOptions>> sweep =
      args.recognition->Sweep();
  if (!sweep.ok()) return usage(sweep.status());
  const std::vector<RecognitionOptions>& configurations = *sweep;
  const RecognitionOptions& base = configurations.front();
  for (const RecognitionOptions& options : configurations) {
    if (options.shape != base.shape || options.distance != base.distance) {
      return usage(absl::InvalidArgumentError(
          "open-ended sweeps colour only: give one descriptor, bins, sign "
          "mode and distance"));
    }
  }
  if (args.runs < 1)
    return usage(absl::InvalidArgumentError("--runs must be >= 1"));
  ProtocolOptions protocol;
  protocol.threshold = args.threshold;

  absl::StatusOr<EvaluationDataset> dataset =
      LoadEvaluationDataset(args.dataset, args.camera_noise);
  if (!dataset.ok()) {
    std::cerr << "objmem-lab evaluate open-ended: "
              << dataset.status().message() << "\n";
    return 1;
  }
  std::vector<std::vector<Experiment>> results(configurations.size());
  if (!args.server.empty()) {
    if (configurations.size() != 1) {
      return usage(
          absl::InvalidArgumentError("--server evaluates one configuration: "
                                     "give one colour space and weight"));
    }
    client::MemoryClient client(args.server, args.robot,
                                std::chrono::seconds(30),
                                Credentials(args.token, args.tls_ca_pem));
    absl::StatusOr<v1::GetMemoryInfoResponse> info = client.GetMemoryInfo();
    if (!info.ok()) {
      std::cerr << "objmem-lab evaluate open-ended: " << info.status() << "\n";
      return 1;
    }
    absl::StatusOr<RecognitionOptions> served =
        ParseRecognitionOptions(info->config().description());
    RecognitionOptions requested = configurations[0];
    if (served.ok()) requested.unknown_threshold = served->unknown_threshold;
    if (!served.ok() || DescribeRecognitionOptions(*served) !=
                            DescribeRecognitionOptions(requested)) {
      std::cerr << "objmem-lab evaluate open-ended: the server's configuration "
                   "differs "
                   "from the requested one; start it with the same flags\n";
      return 1;
    }
    MemoryServerAgent agent(client, dataset->clouds);
    for (int run = 0; run < args.runs; ++run) {
      absl::StatusOr<Experiment> e = RunSimulatedTeacher(
          dataset->teaching, protocol, args.seed + run, agent);
      if (!e.ok()) {
        std::cerr << "objmem-lab evaluate open-ended: " << e.status() << "\n";
        return 1;
      }
      results[0].push_back(*std::move(e));
    }
  } else {
    // Describe every view once per colour description (the shape is shared).
    absl::StatusOr<std::vector<std::vector<float>>> shapes =
        DescribeShapes(dataset->clouds, base.shape);
    if (!shapes.ok()) {
      std::cerr << "objmem-lab evaluate open-ended: "
                << shapes.status().message() << "\n";
      return 1;
    }
    absl::StatusOr<ColorDescriptions> colors =
        ColorDescriptions::Compute(dataset->clouds, configurations);
    if (!colors.ok()) {
      std::cerr << "objmem-lab evaluate open-ended: "
                << colors.status().message() << "\n";
      return 1;
    }
    // The views of each configuration (by_color[views_of[c]]); those
    // sharing a colour share them.
    std::vector<std::pair<ColorOptions, std::vector<ObjectView>>> by_color;
    std::vector<size_t> views_of;
    for (const RecognitionOptions& options : configurations) {
      auto known = std::find_if(
          by_color.begin(), by_color.end(),
          [&](const auto& entry) { return entry.first == options.color; });
      if (known == by_color.end()) {
        const std::vector<std::vector<float>>& color =
            colors->Of(options.color);
        std::vector<ObjectView> list;
        for (size_t v = 0; v < shapes->size(); ++v) {
          list.push_back({(*shapes)[v], color[v]});
        }
        known =
            by_color.emplace(by_color.end(), options.color, std::move(list));
      }
      views_of.push_back(static_cast<size_t>(known - by_color.begin()));
    }
    // Every (configuration, run) is independent: spread them over the cores.
    const size_t jobs = configurations.size() * args.runs;
    for (auto& r : results) r.resize(args.runs);
    std::mutex mutex;  // guards done, failed and the output
    size_t done = 0;
    bool failed = false;
    WorkerPool::Shared().ParallelFor(jobs, [&](size_t job) {
      const size_t c = job / args.runs;
      const int run = static_cast<int>(job % args.runs);
      PerceptualMemoryAgent agent(configurations[c],
                                  by_color[views_of[c]].second);
      absl::StatusOr<Experiment> e = RunSimulatedTeacher(
          dataset->teaching, protocol, args.seed + run, agent);
      std::lock_guard lock(mutex);
      if (!e.ok()) {
        failed = true;
        std::cerr << "objmem-lab evaluate open-ended: " << e.status() << "\n";
        return;
      }
      results[c][run] = *std::move(e);
      std::fprintf(stderr, "\r%zu/%zu experiments", ++done, jobs);
    });
    std::fprintf(stderr, "\n");
    if (failed) return 1;
  }

  json all;
  if (configurations.size() == 1) {
    all = ResultJson(configurations[0], results[0]);
  } else {
    json sweep = json::array();
    for (size_t c = 0; c < configurations.size(); ++c) {
      sweep.push_back(ResultJson(configurations[c], results[c]));
    }
    all = json{{"sweep", sweep}};
  }
  if (!args.plots.empty()) {
    std::filesystem::create_directories(args.plots);
    const std::string data = args.plots + "/open_ended.json";
    std::ofstream(data) << all.dump() << "\n";
    if (RunPlotScript({"--open-ended", data}, args.plots) != 0) {
      std::cerr << "objmem-lab evaluate open-ended: plotting failed\n";
      return 1;
    }
  }
  if (args.json) {
    if (configurations.size() == 1) {
      std::cout << all.dump() << "\n";
    } else {
      std::cout << all.dump() << "\n";
    }
    return 0;
  }
  // The paper's Tables 2–5: one table per colour space (and model).
  std::string current;
  int row = 0;
  for (size_t c = 0; c < configurations.size(); ++c) {
    const json r = ResultJson(configurations[c], results[c]);
    if (c == 0 || ColorOptionsName(configurations[c].color) != current) {
      current = ColorOptionsName(configurations[c].color);
      row = 0;
      std::printf(
          "\n%s\n\n| No. | w | QCI | NLC | AIC | GCA | APA | lack of data |\n"
          "| --- | --- | --- | --- | --- | --- | --- | --- |\n",
          current.c_str());
    }
    const auto cell = [&](const char* key, int digits) {
      char buffer[64];
      std::snprintf(buffer, sizeof(buffer), "%.*f ± %.*f", digits,
                    r[key]["mean"].get<double>(), digits,
                    r[key]["std"].get<double>());
      return std::string(buffer);
    };
    std::printf("| %d | %.1f | %s | %s | %s | %.2f | %.2f | %d/%d |\n", ++row,
                configurations[c].color_weight, cell("qci", 2).c_str(),
                cell("nlc", 2).c_str(), cell("aic", 2).c_str(),
                r["gca"]["mean"].get<double>(), r["apa"]["mean"].get<double>(),
                r["stopped_by_lack_of_data"].get<int>(), args.runs);
  }
  return 0;
}

}  // namespace

void AddEvaluateCommand(CLI::App& app, std::function<int()>& run) {
  CLI::App* evaluate =
      app.add_subcommand("evaluate", "Reproduce the paper's evaluations");
  evaluate->require_subcommand(1);
  auto args = std::make_shared<OpenEndedArguments>();
  CLI::App* cmd = evaluate->add_subcommand(
      "open-ended",
      "The simulated teacher (shared/docs/open-ended-protocol.md)");
  cmd->add_option("--dataset", args->dataset, "one subfolder per category")
      ->required();
  AddCameraNoiseOption(*cmd, args->camera_noise);
  cmd->add_option(
      "--server", args->server,
      "drive a running objmem-server instead of an in-process memory "
      "(its memory is reset between experiments)");
  AddCredentialOptions(*cmd, args->token, args->tls_ca_pem);
  cmd->add_option("--robot", args->robot, "robot id against --server")
      ->capture_default_str();
  args->recognition = std::make_unique<RecognitionFlags>(
      *cmd, ServiceDefaultRecognitionOptions(),
      RecognitionFlags::kShape | RecognitionFlags::kColor |
          RecognitionFlags::kColorWeight | RecognitionFlags::kDistance);
  cmd->add_option("--threshold", args->threshold, "protocol threshold tau")
      ->capture_default_str();
  cmd->add_option("--runs", args->runs, "experiments per configuration")
      ->capture_default_str();
  cmd->add_option("--seed", args->seed,
                  "seed of experiment 0 (experiment k: seed + k)")
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "JSON instead of tables");
  cmd->add_option("--plots", args->plots,
                  "write the data and PNG/SVG figures here");
  cmd->callback([args, &run] { run = [args] { return RunOpenEnded(*args); }; });
  AddOfflineEvaluationCommand(*evaluate, run);
  AddLightingEvaluationCommand(*evaluate, run);
  AddReviewEvaluationCommand(*evaluate, run);
  AddSceneEvaluationCommand(*evaluate, run);
  AddTrackingEvaluationCommand(*evaluate, run);
}

}  // namespace objmem::cli
