#include "evaluation/simulated_teacher.h"

#include <algorithm>
#include <deque>
#include <random>

#include "absl/strings/str_cat.h"

namespace objmem {

std::string_view StopReasonName(StopReason reason) {
  return reason == StopReason::kBreakpoint ? "breakpoint" : "lack_of_data";
}

absl::StatusOr<Experiment> RunSimulatedTeacher(const TeachingDataset& dataset,
                                               const ProtocolOptions& options,
                                               uint64_t seed,
                                               TeachingAgent& agent) {
  const int category_count = static_cast<int>(dataset.categories.size());
  if (category_count == 0) {
    return absl::InvalidArgumentError("the dataset has no category");
  }
  if (!(options.threshold > 0 && options.threshold <= 1) ||
      options.views_per_introduction < 1 || options.breakpoint < 0) {
    return absl::InvalidArgumentError(
        "protocol threshold must be in (0, 1], views per introduction >= 1 "
        "and the breakpoint >= 0");
  }
  // 1. Seeded permutations of the categories and of each one's views.
  std::mt19937_64 rng(seed);
  std::vector<int> order(category_count);
  for (int c = 0; c < category_count; ++c) order[c] = c;
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<std::vector<size_t>> views(category_count);
  for (size_t v = 0; v < dataset.category_of_view.size(); ++v) {
    views[dataset.category_of_view[v]].push_back(v);
  }
  for (std::vector<size_t>& list : views)
    std::shuffle(list.begin(), list.end(), rng);
  std::vector<size_t> next_view(category_count, 0);

  if (absl::Status reset = agent.Reset(); !reset.ok()) return reset;
  Experiment experiment;
  experiment.seed = seed;
  std::vector<int> learned;  // category ids, in introduction order
  std::vector<CategoryRecord> records(category_count);
  for (int c = 0; c < category_count; ++c)
    records[c].name = dataset.categories[c];
  int stored = 0, answers = 0, correct_answers = 0;
  std::vector<float> introduction_accuracies;

  const auto introduce = [&](int category) -> absl::Status {
    learned.push_back(category);
    for (int k = 0; k < options.views_per_introduction &&
                    next_view[category] < views[category].size();
         ++k) {
      const size_t view = views[category][next_view[category]++];
      if (absl::Status taught = agent.Teach(dataset.categories[category], view);
          !taught.ok()) {
        return taught;
      }
      ++records[category].stored;
      ++stored;
    }
    return absl::OkStatus();
  };

  // 2. The first category.
  if (absl::Status first = introduce(order[0]); !first.ok()) return first;
  std::deque<bool> results;  // since the last introduction, the last 3n
  int since_introduction = 0;
  size_t round_robin = 0;
  float accuracy = 0;
  while (true) {
    const int n = static_cast<int>(learned.size());
    // 3.1–3.2: the next learned category and its next unused view.
    const int category = learned[round_robin++ % learned.size()];
    if (next_view[category] >= views[category].size()) {
      experiment.stop = StopReason::kLackOfData;
      if (since_introduction > 0) introduction_accuracies.push_back(accuracy);
      break;
    }
    const size_t view = views[category][next_view[category]++];
    // 3.3–3.4: ask, and correct a wrong answer.
    absl::StatusOr<std::string> answer = agent.Ask(view);
    if (!answer.ok()) return answer.status();
    ++experiment.qci;
    ++answers;
    ++records[category].asks;
    const bool right = *answer == dataset.categories[category];
    if (right) {
      ++correct_answers;
      ++records[category].correct;
    } else {
      if (absl::Status corrected =
              agent.Correct(dataset.categories[category], view);
          !corrected.ok()) {
        return corrected;
      }
      ++records[category].stored;
      ++stored;
    }
    // 3.5: the protocol accuracy over exactly the last 3n results.
    ++since_introduction;
    results.push_back(right);
    while (results.size() > static_cast<size_t>(3 * n)) results.pop_front();
    accuracy =
        static_cast<float>(std::count(results.begin(), results.end(), true)) /
        static_cast<float>(results.size());
    experiment.protocol_accuracy.push_back(accuracy);
    // 3.6: introduce the next category, or 3.7: give up.
    if (since_introduction >= n && accuracy >= options.threshold) {
      introduction_accuracies.push_back(accuracy);
      experiment.gca_by_categories.push_back(
          static_cast<double>(correct_answers) / answers);
      if (n == category_count) {
        experiment.stop = StopReason::kLackOfData;
        break;
      }
      if (absl::Status next = introduce(order[n]); !next.ok()) return next;
      results.clear();
      since_introduction = 0;
    } else if (since_introduction >= 3 * n + options.breakpoint) {
      experiment.stop = StopReason::kBreakpoint;
      break;
    }
  }

  experiment.nlc = static_cast<int>(learned.size());
  // The end state, unless the last introduction just recorded it.
  if (answers > 0 && experiment.gca_by_categories.size() <
                         static_cast<size_t>(experiment.nlc)) {
    experiment.gca_by_categories.push_back(
        static_cast<double>(correct_answers) / answers);
  }
  experiment.aic = static_cast<double>(stored) / experiment.nlc;
  experiment.gca =
      answers > 0 ? static_cast<double>(correct_answers) / answers : 0;
  double sum = 0;
  for (float a : introduction_accuracies) sum += a;
  experiment.apa = introduction_accuracies.empty()
                       ? 0
                       : sum / introduction_accuracies.size();
  for (int category : learned)
    experiment.categories.push_back(records[category]);
  return experiment;
}

}  // namespace objmem
