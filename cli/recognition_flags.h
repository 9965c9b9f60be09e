#ifndef OBJMEM_CLI_RECOGNITION_FLAGS_H_
#define OBJMEM_CLI_RECOGNITION_FLAGS_H_

// The cli room: the objmem and objmem-server programs (one file per objmem
// verb) and the one mapping from command-line flags to RecognitionOptions
// that they share. It may use every room below it; nothing depends on it.

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "recognition/recognition_options.h"

namespace objmem::cli {

// The flags that choose a system configuration, each defined here and
// nowhere else:
//   --descriptor --bins --sign-mode --sign-threshold --padding --vfh-radius
//   --color-space --color-model --color-bins --color-weight --distance
//   --unknown-threshold
// A program adds the groups it uses, with its own defaults (a
// RecognitionOptions, shown in --help), and reads back one configuration
// (Options) or the grid of all those the flags name (Sweep). Every flag but
// --sign-threshold, --padding and --unknown-threshold takes a list
// ("hsv,rgb"); numeric ones also START:STOP:STEP; --distance also "all";
// --color-bins a list of N or NxNxN ("4,8,8x4x4").
//
// Not thread-safe; lives as long as the CLI::App it was added to.
class RecognitionFlags {
 public:
  enum Group : unsigned {
    // --descriptor --bins --sign-mode --sign-threshold --padding --vfh-radius
    kShape = 1,
    kColor = 2,        // --color-space --color-model --color-bins
    kColorWeight = 4,  // --color-weight
    kDistance = 8,     // --distance
    kUnknown = 16,     // --unknown-threshold
    kAll = 31,
  };

  // Adds the flags of `groups` to `app`, defaulting to `defaults`.
  RecognitionFlags(CLI::App& app, const RecognitionOptions& defaults,
                   unsigned groups);
  RecognitionFlags(const RecognitionFlags&) = delete;
  RecognitionFlags& operator=(const RecognitionFlags&) = delete;

  // Whether the command line (or config file) gave any of the flags (of
  // `groups`).
  bool AnyGiven(unsigned groups = kAll) const;

  // Every configuration the flags name, in a fixed order: descriptor, then
  // sign mode and bins (GOOD) or radius (VFH), distance, colour space,
  // colour model (with each of the bins for a histogram), colour weight.
  // InvalidArgument naming the flag for a malformed value, or for a
  // configuration ValidateRecognitionOptions refuses.
  absl::StatusOr<std::vector<RecognitionOptions>> Sweep() const;

  // The one configuration the flags name; InvalidArgument as Sweep, or when
  // a flag names more than one value.
  absl::StatusOr<RecognitionOptions> Options() const;

 private:
  struct Flag {
    std::string name;  // "--bins"
    std::string value;
    CLI::Option* option = nullptr;  // null: not added
    bool given() const { return option != nullptr && option->count() > 0; }
  };
  Flag& Add(CLI::App& app, Flag& flag, const std::string& name,
            std::string default_value, const std::string& help);

  const RecognitionOptions defaults_;
  Flag descriptor_, bins_, sign_mode_, sign_threshold_, padding_, vfh_radius_,
      color_space_, color_model_, color_bins_, color_weight_, distance_,
      unknown_threshold_;
};

}  // namespace objmem::cli

#endif  // OBJMEM_CLI_RECOGNITION_FLAGS_H_
