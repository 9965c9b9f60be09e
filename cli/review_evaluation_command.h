#ifndef OBJMEM_CLI_REVIEW_EVALUATION_COMMAND_H_
#define OBJMEM_CLI_REVIEW_EVALUATION_COMMAND_H_

#include <CLI/CLI.hpp>
#include <functional>

namespace objmem::cli {

// `objmem-lab evaluate review`: what a reviewed answer is worth
// (RunReviewExperiment): a reviewer answering the K most useful
// recognitions of each round (the review queue), one answering K at random,
// and the paper's teacher answering every mistake, on the same seeds; the
// categories learned, the accuracy on held-out views, and how often the
// queue's order finds a mistake. A table, or JSON.
void AddReviewEvaluationCommand(CLI::App& evaluate, std::function<int()>& run);

}  // namespace objmem::cli

#endif  // OBJMEM_CLI_REVIEW_EVALUATION_COMMAND_H_
