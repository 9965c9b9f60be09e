#include "cli/tracking_flags.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"

namespace objmem::cli {

std::string TrackingFlags::FlagOf(std::string_view field) {
  return "--track-" + absl::StrReplaceAll(std::string(field), {{"_", "-"}});
}

TrackingFlags::TrackingFlags(CLI::App& app, const TrackerOptions& defaults)
    : options_(defaults) {
  for (const TrackerOptionField& field : TrackerOptionFields()) {
    const std::string help = field.unit.empty()
                                 ? std::string(field.help)
                                 : absl::StrCat(std::string(field.unit), ": ",
                                                std::string(field.help));
    CLI::Option* option =
        field.real != nullptr
            ? app.add_option(FlagOf(field.name), options_.*field.real, help)
            : app.add_option(FlagOf(field.name), options_.*field.count, help);
    option->capture_default_str()->group("Tracking");
    given_.emplace_back(field.name, option);
  }
}

bool TrackingFlags::Given(std::string_view field) const {
  for (const auto& [name, option] : given_) {
    if (name == field) return option->count() > 0;
  }
  return false;
}

absl::StatusOr<TrackerOptions> TrackingFlags::Options() const {
  if (absl::Status valid = ValidateTrackerOptions(
          options_, [](std::string_view field) { return FlagOf(field); });
      !valid.ok()) {
    return valid;
  }
  return options_;
}

}  // namespace objmem::cli
