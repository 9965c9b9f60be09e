#ifndef OBJMEM_CLI_EVALUATION_FIELDS_H_
#define OBJMEM_CLI_EVALUATION_FIELDS_H_

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>

#include "recognition/recognition_options.h"

namespace objmem::cli {

// --camera-noise SIGMA: every view of the dataset seen through one noisy
// camera (LoadEvaluationDataset's camera_noise), so that a noisy condition
// is one command.
void AddCameraNoiseOption(CLI::App& command, double& camera_noise);

// --teach-from views|scenes: what a frame evaluation's memories are
// taught, the dataset's views as they are or each as a robot's camera sees
// it alone on the table (TeachAsSeenOnTheTable).
void AddTeachFromOption(CLI::App& command, std::string& teach_from);

// The colour fields every `objmem-lab evaluate` command writes for a
// configuration, to its JSON and CSV alike: color_space, color_model (""
// without colour), color_bins ("" unless a histogram), color_weight.
nlohmann::json ColorFields(const RecognitionOptions& options);

}  // namespace objmem::cli

#endif  // OBJMEM_CLI_EVALUATION_FIELDS_H_
