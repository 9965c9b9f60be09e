#ifndef OBJMEM_CLI_LOAD_COMMAND_H_
#define OBJMEM_CLI_LOAD_COMMAND_H_

#include <CLI/CLI.hpp>
#include <functional>

namespace objmem::cli {

// `objmem load`: the load generator. N simulated robots (each its own
// channel and robot id) send a weighted mix of recognize / teach / correct /
// health calls with clouds from a dataset folder, closed-loop or at a target
// total rate, for a duration and/or a request count; bounded and
// self-stopping. Prints throughput, latency percentiles and errors by status
// code (a table, or --json), with a live progress line on stderr.
void AddLoadCommand(CLI::App& app, std::function<int()>& run);

}  // namespace objmem::cli

#endif  // OBJMEM_CLI_LOAD_COMMAND_H_
