#ifndef OBJMEM_CLI_EVALUATE_COMMAND_H_
#define OBJMEM_CLI_EVALUATE_COMMAND_H_

#include <CLI/CLI.hpp>
#include <functional>

namespace objmem::cli {

// `objmem-lab evaluate open-ended`: the simulated teacher over a dataset folder
// (one subfolder per category), in-process or against a running server
// (--server), for one configuration or a sweep (value lists such as
// --color-weight 0:1:0.1 --color-space rgb,yuv,hsv). Prints a table in the
// form of the paper's Tables 2–5, or --json.
void AddEvaluateCommand(CLI::App& app, std::function<int()>& run);

}  // namespace objmem::cli

#endif  // OBJMEM_CLI_EVALUATE_COMMAND_H_
