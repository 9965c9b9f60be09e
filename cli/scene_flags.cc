#include "cli/scene_flags.h"

#include <string_view>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"

namespace objmem::cli {

std::string SceneFlags::FlagOf(std::string_view field) {
  return "--" + absl::StrReplaceAll(std::string(field), {{"_", "-"}});
}

SceneFlags::SceneFlags(CLI::App& app, const SceneOptions& defaults)
    : options_(defaults) {
  using Kind = SceneOptionField::Kind;
  for (const SceneOptionField& field : SceneOptionFields()) {
    const std::string flag = FlagOf(field.name);
    const std::string help = field.unit.empty()
                                 ? std::string(field.help)
                                 : absl::StrCat(std::string(field.unit), ": ",
                                                std::string(field.help));
    CLI::Option* option = nullptr;
    switch (field.kind) {
      case Kind::kVector:
        option = app.add_option(flag, up_, help)->expected(3)->delimiter(',');
        break;
      case Kind::kReal:
        option = app.add_option(flag, options_.*field.real, help)
                     ->capture_default_str();
        break;
      case Kind::kCount:
        option = app.add_option(flag, options_.*field.count, help)
                     ->capture_default_str();
        break;
      case Kind::kSwitch:
        option = app.add_flag(flag, options_.*field.on, help);
        break;
    }
    given_.emplace_back(field.name, option);
  }
}

bool SceneFlags::Given(std::string_view field) const {
  for (const auto& [name, option] : given_) {
    if (name == field) return option->count() > 0;
  }
  return false;
}

SceneOptions SceneFlags::Parsed() const {
  SceneOptions options = options_;
  if (!up_.empty()) options.up = std::array<float, 3>{up_[0], up_[1], up_[2]};
  return options;
}

absl::StatusOr<SceneOptions> SceneFlags::Options() const {
  const SceneOptions options = Parsed();
  if (absl::Status valid = ValidateSceneOptions(
          options, [](std::string_view field) { return FlagOf(field); });
      !valid.ok()) {
    return valid;
  }
  return options;
}

}  // namespace objmem::cli
