#ifndef OBJMEM_CLI_TRACKING_EVALUATION_COMMAND_H_
#define OBJMEM_CLI_TRACKING_EVALUATION_COMMAND_H_

#include <CLI/CLI.hpp>
#include <functional>

namespace objmem::cli {

// `objmem-lab evaluate tracking`: synthetic sequences of the dataset's
// views (EvaluateTracking), one row per scenario and one for all: CLEAR
// MOT and the identity measures, recognition per frame, fused and at each
// track's end, and the calibration of the fused confidence. A table, or
// JSON with the reliability bins.
void AddTrackingEvaluationCommand(CLI::App& evaluate,
                                  std::function<int()>& run);

}  // namespace objmem::cli

#endif  // OBJMEM_CLI_TRACKING_EVALUATION_COMMAND_H_
