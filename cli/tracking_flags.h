#ifndef OBJMEM_CLI_TRACKING_FLAGS_H_
#define OBJMEM_CLI_TRACKING_FLAGS_H_

#include <CLI/CLI.hpp>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "tracking/tracker_options.h"

namespace objmem::cli {

// The flags of TrackerOptions: one per TrackerOptionFields entry, its name
// with dashes after --track- (--track-confirm-frames), its help and unit
// from the table. objmem-server takes them as every session's defaults;
// objmem track sends the ones given when it opens its session.
//
// Not thread-safe; lives as long as the CLI::App it was added to.
class TrackingFlags {
 public:
  TrackingFlags(CLI::App& app, const TrackerOptions& defaults);
  TrackingFlags(const TrackingFlags&) = delete;
  TrackingFlags& operator=(const TrackingFlags&) = delete;

  // The options the flags give over the defaults. InvalidArgument naming
  // the flag and its limit when ValidateTrackerOptions refuses them.
  absl::StatusOr<TrackerOptions> Options() const;
  // The same, unchecked (for a client that sends only the flags given).
  const TrackerOptions& Parsed() const { return options_; }
  // Whether the command line gave the flag of this field, once parsed.
  bool Given(std::string_view field) const;

  // "--track-confirm-frames" for "confirm_frames".
  static std::string FlagOf(std::string_view field);

 private:
  TrackerOptions options_;
  std::vector<std::pair<std::string_view, const CLI::Option*>> given_;
};

}  // namespace objmem::cli

#endif  // OBJMEM_CLI_TRACKING_FLAGS_H_
