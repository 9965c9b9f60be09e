#ifndef OBJMEM_CLI_OFFLINE_EVALUATION_COMMAND_H_
#define OBJMEM_CLI_OFFLINE_EVALUATION_COMMAND_H_

#include <CLI/CLI.hpp>
#include <functional>

namespace objmem::cli {

// `objmem-lab evaluate offline`: stratified k-fold cross-validation of 1-NN
// over any grid of configurations (descriptors, GOOD bins and sign modes,
// VFH radii, distance functions, colour), the paper's Table 1. Descriptors
// are cached on disk by configuration and file content, both cores are
// used, and the results go out as a table sorted best first, CSV or JSON.
void AddOfflineEvaluationCommand(CLI::App& evaluate, std::function<int()>& run);

}  // namespace objmem::cli

#endif  // OBJMEM_CLI_OFFLINE_EVALUATION_COMMAND_H_
