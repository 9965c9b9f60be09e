#ifndef OBJMEM_CLI_SCENE_FLAGS_H_
#define OBJMEM_CLI_SCENE_FLAGS_H_

#include <CLI/CLI.hpp>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "scene/scene_options.h"

namespace objmem::cli {

// The flags of SceneOptions: one per SceneOptionFields entry, its name
// with dashes (--up X,Y,Z, --plane-distance, ..., --table-aligned-frame),
// its help and unit from the table. objmem-server takes them as its
// defaults for RecognizeScene; objmem recognize-scene sends the ones given
// with each request; objmem-lab evaluate scenes segments with them.
//
// Not thread-safe; lives as long as the CLI::App it was added to.
class SceneFlags {
 public:
  SceneFlags(CLI::App& app, const SceneOptions& defaults);
  SceneFlags(const SceneFlags&) = delete;
  SceneFlags& operator=(const SceneFlags&) = delete;

  // The options the flags give over the defaults. InvalidArgument naming
  // the flag and its limit when ValidateSceneOptions refuses them.
  absl::StatusOr<SceneOptions> Options() const;
  // The same, unchecked: for a client that sends only the flags given, to
  // be checked with the server's defaults under them.
  SceneOptions Parsed() const;

  // Whether the command line gave the flag of this option field
  // ("cluster_tolerance"), once parsed.
  bool Given(std::string_view field) const;

  // "--cluster-tolerance" for "cluster_tolerance".
  static std::string FlagOf(std::string_view field);

 private:
  SceneOptions options_;
  std::vector<float> up_;
  // Each field's option, to tell which were given.
  std::vector<std::pair<std::string_view, const CLI::Option*>> given_;
};

}  // namespace objmem::cli

#endif  // OBJMEM_CLI_SCENE_FLAGS_H_
