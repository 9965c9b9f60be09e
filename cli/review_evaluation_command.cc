#include "cli/review_evaluation_command.h"

#include <cstdio>
#include <iostream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>

#include "cli/recognition_flags.h"
#include "evaluation/evaluation_dataset.h"
#include "evaluation/review_evaluation.h"
#include "evaluation/view_descriptions.h"
#include "memory/worker_pool.h"

namespace objmem::cli {
namespace {

using nlohmann::json;

struct ReviewArguments {
  std::string dataset;
  std::unique_ptr<RecognitionFlags> recognition;
  ReviewExperimentOptions experiment;
  int runs = 10;
  uint64_t seed = 1;
  bool json = false;
};

constexpr Reviewer kReviewers[] = {Reviewer::kQueue, Reviewer::kRandom,
                                   Reviewer::kTeacher};
// The usefulness bins of the calibration: [edge[i], edge[i + 1]).
constexpr double kEdges[] = {0.0, 0.5, 0.7, 0.8, 0.9, 0.95, 1.0000001};

double Mean(const std::vector<double>& values) {
  double sum = 0;
  for (double v : values) sum += v;
  return values.empty() ? 0 : sum / static_cast<double>(values.size());
}

json ReviewerJson(Reviewer reviewer,
                  const std::vector<ReviewExperiment>& runs) {
  std::vector<double> answers, corrections, categories, accuracy, initial, gain;
  for (const ReviewExperiment& e : runs) {
    const ReviewRound last = e.rounds.empty() ? ReviewRound{} : e.rounds.back();
    answers.push_back(last.answers);
    corrections.push_back(last.corrections);
    categories.push_back(last.categories);
    accuracy.push_back(last.accuracy);
    initial.push_back(e.initial_accuracy);
    gain.push_back(last.answers == 0
                       ? 0
                       : 100.0 * (last.accuracy - e.initial_accuracy) /
                             last.answers);
  }
  json rounds = json::array();
  for (size_t r = 0; !runs.empty() && r < runs[0].rounds.size(); ++r) {
    std::vector<double> a;
    for (const ReviewExperiment& e : runs) {
      if (r < e.rounds.size()) a.push_back(e.rounds[r].accuracy);
    }
    rounds.push_back(Mean(a));
  }
  return {{"reviewer", std::string(ReviewerName(reviewer))},
          {"answers", Mean(answers)},
          {"corrections", Mean(corrections)},
          {"categories", Mean(categories)},
          {"initial_accuracy", Mean(initial)},
          {"accuracy", Mean(accuracy)},
          {"accuracy_points_per_answer", Mean(gain)},
          {"accuracy_by_round", rounds}};
}

// How often an answer of each usefulness was wrong, over the queue's runs.
json Calibration(const std::vector<ReviewExperiment>& runs) {
  json bins = json::array();
  for (size_t b = 0; b + 1 < std::size(kEdges); ++b) {
    int count = 0, wrong = 0;
    for (const ReviewExperiment& e : runs) {
      for (const auto& [usefulness, was_wrong] : e.doubts) {
        if (usefulness < kEdges[b] || usefulness >= kEdges[b + 1]) continue;
        ++count;
        wrong += was_wrong;
      }
    }
    bins.push_back(
        {{"from", kEdges[b]},
         {"to", std::min(1.0, kEdges[b + 1])},
         {"answers", count},
         {"wrong", count == 0 ? 0.0 : static_cast<double>(wrong) / count}});
  }
  return bins;
}

int RunReviewEvaluation(const ReviewArguments& args) {
  const char* const verb = "objmem-lab evaluate review";
  absl::StatusOr<RecognitionOptions> recognition = args.recognition->Options();
  if (!recognition.ok()) {
    std::cerr << verb << ": " << recognition.status().message() << "\n";
    return 1;
  }
  if (args.runs < 1) {
    std::cerr << verb << ": --runs is " << args.runs
              << "; it must be 1 or more\n";
    return 1;
  }
  absl::StatusOr<EvaluationDataset> dataset =
      LoadEvaluationDataset(args.dataset);
  if (!dataset.ok()) {
    std::cerr << verb << ": " << dataset.status().message() << "\n";
    return 1;
  }
  absl::StatusOr<std::vector<std::vector<float>>> shapes =
      DescribeShapes(dataset->clouds, recognition->shape);
  if (!shapes.ok()) {
    std::cerr << verb << ": " << shapes.status().message() << "\n";
    return 1;
  }
  absl::StatusOr<std::vector<std::vector<float>>> colors =
      DescribeColors(dataset->clouds, recognition->color);
  if (!colors.ok()) {
    std::cerr << verb << ": " << colors.status().message() << "\n";
    return 1;
  }
  std::vector<ObjectView> views;
  for (size_t v = 0; v < shapes->size(); ++v) {
    views.push_back({(*shapes)[v], (*colors)[v]});
  }
  // Every (reviewer, run) on the same seeds, spread over the cores.
  const size_t reviewers = std::size(kReviewers);
  std::vector<std::vector<ReviewExperiment>> results(
      reviewers, std::vector<ReviewExperiment>(args.runs));
  std::mutex mutex;
  absl::Status failed;
  WorkerPool::Shared().ParallelFor(reviewers * args.runs, [&](size_t job) {
    const size_t r = job / args.runs;
    const int run = static_cast<int>(job % args.runs);
    absl::StatusOr<ReviewExperiment> e =
        RunReviewExperiment(dataset->teaching, views, *recognition,
                            args.experiment, kReviewers[r], args.seed + run);
    std::lock_guard lock(mutex);
    if (!e.ok()) {
      if (failed.ok()) failed = e.status();
      return;
    }
    results[r][run] = *std::move(e);
  });
  if (!failed.ok()) {
    std::cerr << verb << ": " << failed.message() << "\n";
    return 1;
  }
  json table = json::array();
  for (size_t r = 0; r < reviewers; ++r) {
    table.push_back(ReviewerJson(kReviewers[r], results[r]));
  }
  const json out = {{"configuration", DescribeRecognitionOptions(*recognition)},
                    {"categories", dataset->teaching.categories.size()},
                    {"initial_categories", args.experiment.initial_categories},
                    {"answers_per_round", args.experiment.answers_per_round},
                    {"round_size", args.experiment.round_size},
                    {"runs", args.runs},
                    {"reviewers", table},
                    {"calibration", Calibration(results[0])}};
  if (args.json) {
    std::cout << out.dump() << "\n";
    return 0;
  }
  std::printf(
      "| reviewer | answers | of them wrong | categories | accuracy (from "
      "%.3f) | pp of accuracy per answer |\n| --- | --- | --- | --- | --- | "
      "--- "
      "|\n",
      table[0]["initial_accuracy"].get<double>());
  for (const json& row : table) {
    std::printf("| %s | %.1f | %.1f | %.1f of %zu | %.3f | %.2f |\n",
                row["reviewer"].get<std::string>().c_str(),
                row["answers"].get<double>(), row["corrections"].get<double>(),
                row["categories"].get<double>(),
                dataset->teaching.categories.size(),
                row["accuracy"].get<double>(),
                row["accuracy_points_per_answer"].get<double>());
  }
  std::printf("\n| usefulness | answers | wrong |\n| --- | --- | --- |\n");
  for (const json& bin : out["calibration"]) {
    std::printf("| %.2f–%.2f | %d | %.3f |\n", bin["from"].get<double>(),
                bin["to"].get<double>(), bin["answers"].get<int>(),
                bin["wrong"].get<double>());
  }
  return 0;
}

}  // namespace

void AddReviewEvaluationCommand(CLI::App& evaluate, std::function<int()>& run) {
  auto args = std::make_shared<ReviewArguments>();
  CLI::App* cmd = evaluate.add_subcommand(
      "review",
      "What a reviewed answer is worth: the review queue's K most useful "
      "answers per round against K at random and against the paper's teacher");
  cmd->add_option("--dataset", args->dataset, "one subfolder per category")
      ->required();
  args->recognition = std::make_unique<RecognitionFlags>(
      *cmd, ServiceDefaultRecognitionOptions(),
      RecognitionFlags::kShape | RecognitionFlags::kColor |
          RecognitionFlags::kColorWeight | RecognitionFlags::kDistance);
  cmd->add_option("--answers", args->experiment.answers_per_round,
                  "answers per round (K) of the queue's and random reviewers")
      ->capture_default_str();
  cmd->add_option("--round", args->experiment.round_size,
                  "recognitions per round")
      ->capture_default_str();
  cmd->add_option("--initial-categories", args->experiment.initial_categories,
                  "categories the memory knows at the start (the others "
                  "appear only among the recognitions)")
      ->capture_default_str();
  cmd->add_option("--initial-views", args->experiment.initial_views,
                  "views each initial category is taught from")
      ->capture_default_str();
  cmd->add_option("--test-fraction", args->experiment.test_fraction,
                  "each category's views held out to measure the accuracy")
      ->capture_default_str();
  cmd->add_option("--runs", args->runs, "experiments per reviewer")
      ->capture_default_str();
  cmd->add_option("--seed", args->seed,
                  "seed of experiment 0 (experiment k: seed + k)")
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "JSON instead of tables");
  cmd->callback(
      [args, &run] { run = [args] { return RunReviewEvaluation(*args); }; });
}

}  // namespace objmem::cli
