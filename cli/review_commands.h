#ifndef OBJMEM_CLI_REVIEW_COMMANDS_H_
#define OBJMEM_CLI_REVIEW_COMMANDS_H_

#include <CLI/CLI.hpp>
#include <functional>

namespace objmem::cli {

// The review queue on a running server: `objmem review list [--answered]
// [--limit N] [--json]` prints the pending entries, most useful first (or
// the answered, latest first); `objmem review show ID [--json]` one entry
// with its neighbours (--json: and its cloud); `objmem review confirm ID`,
// `objmem review correct ID LABEL` and `objmem review skip ID` answer one
// (AnswerReview: a confirm or correct teaches its view, once however many
// reviewers answer). Connection options and failures as the memory verbs'.
void AddReviewCommands(CLI::App& app, std::function<int()>& run);

}  // namespace objmem::cli

#endif  // OBJMEM_CLI_REVIEW_COMMANDS_H_
