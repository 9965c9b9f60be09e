#ifndef OBJMEM_CLI_DESCRIBE_COMMAND_H_
#define OBJMEM_CLI_DESCRIBE_COMMAND_H_

#include <CLI/CLI.hpp>
#include <functional>

namespace objmem::cli {

// `objmem-lab describe [options] FILE...`: prints each file's descriptor, one
// line per file ("path<TAB>v1<TAB>v2..."; colour values appended when a
// colour space is set) or, with --json, one JSON object per line with the
// reference frame, bounding box and projection order. Registers the
// subcommand on `app`; `run` is set to the function that executes it and
// returns the process exit code.
void AddDescribeCommand(CLI::App& app, std::function<int()>& run);

}  // namespace objmem::cli

#endif  // OBJMEM_CLI_DESCRIBE_COMMAND_H_
