#ifndef OBJMEM_CLI_SCENE_FLAGS_H_
#define OBJMEM_CLI_SCENE_FLAGS_H_

#include <CLI/CLI.hpp>
#include <vector>

#include "absl/status/statusor.h"
#include "scene/scene_options.h"

namespace objmem::cli {

// The flags of SceneOptions, each the option's name with dashes, defined
// here and nowhere else:
//   --up X,Y,Z --plane-distance --min-plane-points --max-plane-tilt-degrees
//   --min-height --max-height --cluster-tolerance --min-object-voxels
//   --max-object-voxels --max-range --max-objects --voxel-size
//   --table-aligned-frame
// objmem-server takes them as its defaults for RecognizeScene; objmem
// recognize-scene sends the ones given with each request; objmem evaluate
// scenes segments with them.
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

  // "--cluster-tolerance" for "cluster_tolerance".
  static std::string FlagOf(const std::string& field);

 private:
  SceneOptions options_;
  std::vector<float> up_;
};

}  // namespace objmem::cli

#endif  // OBJMEM_CLI_SCENE_FLAGS_H_
