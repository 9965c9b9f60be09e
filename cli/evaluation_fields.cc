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

void AddCameraNoiseOption(CLI::App& command, double& camera_noise) {
  command
      .add_option("--camera-noise", camera_noise,
                  "colour noise of one camera on every view, taught and "
                  "tested alike: Gaussian sigma of 255 per R, G, B, seeded "
                  "by file name (0: the views as recorded)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 255.0));
}

void AddTeachFromOption(CLI::App& command, std::string& teach_from) {
  command
      .add_option("--teach-from", teach_from,
                  "what the memories are taught: the dataset's views, or each "
                  "view as a robot's camera sees it alone on the table "
                  "(scenes)")
      ->capture_default_str()
      ->check(CLI::IsMember({"views", "scenes"}));
}

}  // namespace objmem::cli
