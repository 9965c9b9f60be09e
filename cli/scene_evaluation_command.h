#ifndef OBJMEM_CLI_SCENE_EVALUATION_COMMAND_H_
#define OBJMEM_CLI_SCENE_EVALUATION_COMMAND_H_

#include <CLI/CLI.hpp>
#include <functional>

namespace objmem::cli {

// `objmem-lab evaluate scenes`: synthetic table-top frames of the dataset's
// views (EvaluateScenes), one row per gap (and one at the table's edge):
// detection (found, missed, split, merged, spurious), recognition of the
// found objects beside the same views alone, and the median time of each
// stage. A table, CSV, JSON, and with --plots a figure of a rendered scene
// with each object's box and label.
void AddSceneEvaluationCommand(CLI::App& evaluate, std::function<int()>& run);

}  // namespace objmem::cli

#endif  // OBJMEM_CLI_SCENE_EVALUATION_COMMAND_H_
