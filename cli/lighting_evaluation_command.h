#ifndef OBJMEM_CLI_LIGHTING_EVALUATION_COMMAND_H_
#define OBJMEM_CLI_LIGHTING_EVALUATION_COMMAND_H_

#include <CLI/CLI.hpp>
#include <functional>

namespace objmem::cli {

// `objmem-lab evaluate lighting`: the offline protocol with each fold's test
// views under changed light (brightness, colour temperature, a local lamp,
// sensor noise; EvaluateLighting), for every colour space and model and the
// shape-only baseline. A table per change, CSV, JSON, and figures.
void AddLightingEvaluationCommand(CLI::App& evaluate,
                                  std::function<int()>& run);

}  // namespace objmem::cli

#endif  // OBJMEM_CLI_LIGHTING_EVALUATION_COMMAND_H_
