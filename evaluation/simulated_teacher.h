#ifndef OBJMEM_EVALUATION_SIMULATED_TEACHER_H_
#define OBJMEM_EVALUATION_SIMULATED_TEACHER_H_

// The evaluation room: the paper's two evaluations (the simulated teacher's
// open-ended protocol and k-fold cross-validation), the agents they drive
// (an in-process memory, or a server through the client library), dataset
// loading and the descriptor cache. It may use the memory and client rooms,
// and cloud_io privately.

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace objmem {

// The learner as the simulated teacher sees it: three actions on views,
// which the teacher names by their index in its dataset. An in-process
// memory and a remote objmem-server both implement it.
class TeachingAgent {
 public:
  virtual ~TeachingAgent() = default;
  // Starts an experiment with an empty memory.
  virtual absl::Status Reset() = 0;
  // teach: store the view under the label.
  virtual absl::Status Teach(const std::string& label, size_t view) = 0;
  // ask: the recognized label ("" for unknown).
  virtual absl::StatusOr<std::string> Ask(size_t view) = 0;
  // correct: after a wrong answer to the last Ask, store that view under
  // its true label.
  virtual absl::Status Correct(const std::string& label, size_t view) = 0;
};

// A labelled dataset: every view's category, categories numbered 0..n-1.
struct TeachingDataset {
  std::vector<std::string> categories;
  std::vector<int> category_of_view;
};

struct ProtocolOptions {
  float threshold = 0.8f;  // tau; the original protocol used 0.67
  int views_per_introduction = 3;
  int breakpoint = 100;  // B
};

enum class StopReason { kLackOfData, kBreakpoint };
std::string_view StopReasonName(StopReason reason);

struct CategoryRecord {
  std::string name;
  int stored = 0;  // taught + corrected
  int asks = 0;
  int correct = 0;
};

// One experiment's outcome (shared/docs/open-ended-protocol.md).
struct Experiment {
  uint64_t seed = 0;
  int nlc = 0;     // categories introduced
  int qci = 0;     // question/correction iterations
  double aic = 0;  // stored instances / NLC
  double gca = 0;  // correct answers / answers
  double apa = 0;  // mean of the protocol accuracies at introductions
  StopReason stop = StopReason::kLackOfData;
  std::vector<CategoryRecord> categories;  // in introduction order
  // Protocol accuracy after every iteration (for the accuracy plot).
  std::vector<float> protocol_accuracy;
  // gca_by_categories[k]: the global classification accuracy so far when
  // k + 1 categories had been learned (each introduction, and the end).
  std::vector<double> gca_by_categories;
};

// Runs one experiment of the Test-then-Train protocol exactly as
// shared/docs/open-ended-protocol.md pins it down: categories and the views
// inside each category shuffled with `seed`, each view used at most once,
// round-robin questions over the learned categories, a sliding window of
// exactly 3n results, introduction when at least n iterations passed and the
// protocol accuracy reaches the threshold, breakpoint after 3n + B
// iterations without one. Errors from the agent end the experiment.
absl::StatusOr<Experiment> RunSimulatedTeacher(const TeachingDataset& dataset,
                                               const ProtocolOptions& options,
                                               uint64_t seed,
                                               TeachingAgent& agent);

}  // namespace objmem

#endif  // OBJMEM_EVALUATION_SIMULATED_TEACHER_H_
