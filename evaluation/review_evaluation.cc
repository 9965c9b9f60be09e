#include "evaluation/review_evaluation.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <set>
#include <string>

#include "absl/strings/str_cat.h"
#include "memory/answer_doubt.h"
#include "memory/perceptual_memory.h"

namespace objmem {
namespace {

// One recognition of a round.
struct Seen {
  size_t view = 0;
  std::string answer;
  std::optional<AnswerDoubt> doubt;
  std::string key;  // DoubtKey, with a doubt
};

absl::Status Check(const TeachingDataset& dataset,
                   const ReviewExperimentOptions& options) {
  if (options.round_size < 1) {
    return absl::InvalidArgumentError(absl::StrCat(
        "round_size is ", options.round_size, "; it must be 1 or more"));
  }
  if (options.answers_per_round < 1) {
    return absl::InvalidArgumentError(absl::StrCat("answers_per_round is ",
                                                   options.answers_per_round,
                                                   "; it must be 1 or more"));
  }
  if (options.initial_views < 1) {
    return absl::InvalidArgumentError(absl::StrCat(
        "initial_views is ", options.initial_views, "; it must be 1 or more"));
  }
  if (!(options.test_fraction > 0 && options.test_fraction < 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("test_fraction is ", options.test_fraction,
                     "; it must lie strictly between 0 and 1"));
  }
  if (options.initial_categories < 1 ||
      options.initial_categories >
          static_cast<int>(dataset.categories.size())) {
    return absl::InvalidArgumentError(absl::StrCat(
        "initial_categories is ", options.initial_categories,
        "; it must be 1 to the dataset's ", dataset.categories.size()));
  }
  return absl::OkStatus();
}

}  // namespace

std::string_view ReviewerName(Reviewer reviewer) {
  switch (reviewer) {
    case Reviewer::kQueue:
      return "queue";
    case Reviewer::kRandom:
      return "random";
    case Reviewer::kTeacher:
      return "teacher";
  }
  return "?";
}

absl::StatusOr<ReviewExperiment> RunReviewExperiment(
    const TeachingDataset& dataset, const std::vector<ObjectView>& views,
    const RecognitionOptions& recognition,
    const ReviewExperimentOptions& options, Reviewer reviewer, uint64_t seed) {
  if (absl::Status valid = Check(dataset, options); !valid.ok()) return valid;
  absl::StatusOr<std::unique_ptr<PerceptualMemory>> created =
      PerceptualMemory::Create(recognition);
  if (!created.ok()) return created.status();
  PerceptualMemory& memory = **created;
  std::mt19937_64 random(seed);

  // Each category's views, shuffled: the first held out, then the initial
  // views of a known category, then the stream's.
  const size_t category_count = dataset.categories.size();
  std::vector<std::vector<size_t>> of_category(category_count);
  for (size_t v = 0; v < dataset.category_of_view.size(); ++v) {
    of_category[static_cast<size_t>(dataset.category_of_view[v])].push_back(v);
  }
  std::vector<size_t> order(category_count);
  for (size_t c = 0; c < category_count; ++c) order[c] = c;
  std::shuffle(order.begin(), order.end(), random);
  std::vector<size_t> test, stream;
  ReviewExperiment experiment;
  experiment.seed = seed;
  experiment.reviewer = reviewer;
  experiment.initial_categories = options.initial_categories;
  const Provenance provenance{"reviewer", 0, LearningEvent::kTeach};
  // A view's true label, which every answer is taught under.
  const auto truth = [&](size_t view) -> const std::string& {
    return dataset
        .categories[static_cast<size_t>(dataset.category_of_view[view])];
  };
  const auto teach = [&](size_t view) {
    return memory.Teach(truth(view), views[view], provenance).status();
  };
  for (size_t rank = 0; rank < category_count; ++rank) {
    std::vector<size_t>& list = of_category[order[rank]];
    std::shuffle(list.begin(), list.end(), random);
    const size_t held = static_cast<size_t>(
        std::ceil(options.test_fraction * static_cast<double>(list.size())));
    size_t next = std::min(held, list.size());
    test.insert(test.end(), list.begin(), list.begin() + next);
    if (static_cast<int>(rank) < options.initial_categories) {
      for (int i = 0; i < options.initial_views && next < list.size(); ++i) {
        if (absl::Status taught = teach(list[next++]); !taught.ok()) {
          return taught;
        }
      }
    }
    stream.insert(stream.end(), list.begin() + next, list.end());
  }
  std::shuffle(stream.begin(), stream.end(), random);

  const auto accuracy = [&]() -> absl::StatusOr<double> {
    int right = 0;
    for (size_t view : test) {
      absl::StatusOr<RecognitionResult> result = memory.Recognize(views[view]);
      if (!result.ok()) return result.status();
      right += result->label == truth(view);
    }
    return test.empty() ? 0.0 : static_cast<double>(right) / test.size();
  };
  absl::StatusOr<double> initial = accuracy();
  if (!initial.ok()) return initial.status();
  experiment.initial_accuracy = *initial;

  ReviewRound totals;
  for (size_t first = 0; first < stream.size();
       first += static_cast<size_t>(options.round_size)) {
    const size_t end = std::min(
        stream.size(), first + static_cast<size_t>(options.round_size));
    std::vector<Seen> round;
    for (size_t i = first; i < end; ++i) {
      absl::StatusOr<RecognitionResult> result =
          memory.Recognize(views[stream[i]], kDoubtNeighbours);
      if (!result.ok()) return result.status();
      Seen& seen = round.emplace_back();
      seen.view = stream[i];
      seen.answer = result->label;
      seen.doubt = DoubtOf(*result);
      if (seen.doubt) {
        seen.key = DoubtKey(*result, *seen.doubt);
        experiment.doubts.emplace_back(seen.doubt->usefulness,
                                       seen.answer != truth(seen.view));
      }
    }
    // Whom the reviewer answers.
    std::vector<const Seen*> answered;
    const size_t k = static_cast<size_t>(options.answers_per_round);
    switch (reviewer) {
      case Reviewer::kQueue: {
        // As the server's queue: measured doubts only, one per key, the
        // most useful first.
        std::set<std::string> keys;
        std::vector<const Seen*> doubted;
        for (const Seen& seen : round) {
          if (seen.doubt) doubted.push_back(&seen);
        }
        std::stable_sort(doubted.begin(), doubted.end(),
                         [](const Seen* a, const Seen* b) {
                           return a->doubt->usefulness > b->doubt->usefulness;
                         });
        for (const Seen* seen : doubted) {
          if (answered.size() == k) break;
          if (keys.insert(seen->key).second) answered.push_back(seen);
        }
        break;
      }
      case Reviewer::kRandom: {
        std::vector<const Seen*> all;
        for (const Seen& seen : round) all.push_back(&seen);
        std::shuffle(all.begin(), all.end(), random);
        all.resize(std::min(k, all.size()));
        answered = all;
        break;
      }
      case Reviewer::kTeacher:
        for (const Seen& seen : round) {
          if (seen.answer != truth(seen.view)) {
            answered.push_back(&seen);
          }
        }
        break;
    }
    for (const Seen* seen : answered) {
      ++totals.answers;
      totals.corrections += seen->answer != truth(seen->view);
      if (absl::Status taught = teach(seen->view); !taught.ok()) return taught;
    }
    absl::StatusOr<double> now = accuracy();
    if (!now.ok()) return now.status();
    totals.accuracy = *now;
    totals.categories = static_cast<int>(memory.Categories().size());
    experiment.rounds.push_back(totals);
  }
  return experiment;
}

}  // namespace objmem
