#ifndef OBJMEM_CLI_EVALUATION_FIELDS_H_
#define OBJMEM_CLI_EVALUATION_FIELDS_H_

#include <nlohmann/json.hpp>

#include "recognition/recognition_options.h"

namespace objmem::cli {

// The colour fields every `objmem-lab evaluate` command writes for a
// configuration, to its JSON and CSV alike: color_space, color_model (""
// without colour), color_bins ("" unless a histogram), color_weight.
nlohmann::json ColorFields(const RecognitionOptions& options);

}  // namespace objmem::cli

#endif  // OBJMEM_CLI_EVALUATION_FIELDS_H_
