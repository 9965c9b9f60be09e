#ifndef OBJMEM_CLI_MEMORY_COMMANDS_H_
#define OBJMEM_CLI_MEMORY_COMMANDS_H_

#include <CLI/CLI.hpp>
#include <functional>

namespace objmem::cli {

// The verbs that talk to an objmem-server: teach, recognize,
// recognize-scene, correct,
// categories, instances, delete, forget, info and import. Each takes
// --server ADDR, --robot ID and --json. A failed call prints the gRPC status
// name and message on stderr and exits 1; usage errors exit 2.
void AddMemoryCommands(CLI::App& app, std::function<int()>& run);

}  // namespace objmem::cli

#endif  // OBJMEM_CLI_MEMORY_COMMANDS_H_
