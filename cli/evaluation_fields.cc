#include "cli/evaluation_fields.h"

#include <string>

#include "cloud/float_text.h"

namespace objmem::cli {

nlohmann::json ColorFields(const RecognitionOptions& options) {
  const ColorOptions& color = options.color;
  const bool colored = color.space != ColorSpace::kNone;
  return {{"color_space", std::string(ColorSpaceName(color.space))},
          {"color_model",
           colored ? std::string(ColorModelName(color.model)) : std::string()},
          {"color_bins", colored && IsColorHistogram(color.model)
                             ? ColorBinsName(color.bins)
                             : std::string()},
          {"color_weight", JsonFloat(options.color_weight)}};
}

}  // namespace objmem::cli
