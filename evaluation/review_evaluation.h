#ifndef OBJMEM_EVALUATION_REVIEW_EVALUATION_H_
#define OBJMEM_EVALUATION_REVIEW_EVALUATION_H_

#include <cstdint>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "evaluation/simulated_teacher.h"
#include "recognition/object_view.h"
#include "recognition/recognition_options.h"

namespace objmem {

// Who answers a fleet's recognitions after each round.
enum class Reviewer {
  kQueue,    // the K most useful of the round (the server's review queue)
  kRandom,   // K of the round at random
  kTeacher,  // every wrong answer of the round (the paper's teacher)
};
std::string_view ReviewerName(Reviewer reviewer);

struct ReviewExperimentOptions {
  // Categories the memory knows at the start, each from this many views;
  // the others appear only in the robots' stream.
  int initial_categories = 10;
  int initial_views = 1;
  // Recognitions per round, and the answers a queue or random reviewer
  // gives after each (K).
  int round_size = 100;
  int answers_per_round = 10;
  // Each category's views held out to measure the accuracy.
  double test_fraction = 0.2;
};

struct ReviewRound {
  int answers = 0;      // so far
  int corrections = 0;  // answers that were wrong, so far
  int categories = 0;   // in the memory
  double accuracy = 0;  // on the held-out views
};

// One experiment: the dataset's views split per category (seeded), a
// memory taught the initial categories, then the rest of the views
// recognized in rounds, as a fleet's robots would meet them (shuffled), and
// after each round the reviewer's answers taught (the view under its true
// label: a confirm or a correction).
struct ReviewExperiment {
  uint64_t seed = 0;
  Reviewer reviewer = Reviewer::kQueue;
  double initial_accuracy = 0;
  int initial_categories = 0;
  std::vector<ReviewRound> rounds;
  // Every stream recognition with a measured doubt: its usefulness and
  // whether it was wrong (how well the queue's order finds mistakes).
  std::vector<std::pair<double, bool>> doubts;
};

// InvalidArgument naming the option for options out of range (a round or
// answer count below 1, a test fraction outside (0, 1), more initial
// categories than the dataset has); the memory's errors otherwise.
absl::StatusOr<ReviewExperiment> RunReviewExperiment(
    const TeachingDataset& dataset, const std::vector<ObjectView>& views,
    const RecognitionOptions& recognition,
    const ReviewExperimentOptions& options, Reviewer reviewer, uint64_t seed);

}  // namespace objmem

#endif  // OBJMEM_EVALUATION_REVIEW_EVALUATION_H_
