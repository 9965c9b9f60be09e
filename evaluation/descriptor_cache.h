#ifndef OBJMEM_EVALUATION_DESCRIPTOR_CACHE_H_
#define OBJMEM_EVALUATION_DESCRIPTOR_CACHE_H_

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "evaluation/evaluation_dataset.h"
#include "recognition/shape_descriptor.h"

namespace objmem {

// Shape descriptors of a dataset's views kept on disk, keyed by the shape
// configuration and each file's bytes, so a sweep computes each descriptor
// once across runs. A file is written under a temporary name and renamed,
// so a reader never sees half of one.
//
// Thread-safe: several processes may share one directory.
class DescriptorCache {
 public:
  // $XDG_CACHE_HOME/objmem/descriptors, else ~/.cache/objmem/descriptors.
  static std::string DefaultDirectory();

  explicit DescriptorCache(std::string directory)
      : directory_(std::move(directory)) {}

  // Called after each view with the number done so far and the total.
  using Progress = std::function<void(size_t done, size_t total)>;

  // Every view's shape descriptor under `shape`, from the cache where it
  // has them and computed on all cores otherwise. InvalidArgument naming the
  // file for a view that cannot be described.
  absl::StatusOr<std::vector<std::vector<float>>> Describe(
      const EvaluationDataset& dataset, const ShapeDescriptorOptions& shape,
      const Progress& progress = {}) const;

 private:
  const std::string directory_;
};

}  // namespace objmem

#endif  // OBJMEM_EVALUATION_DESCRIPTOR_CACHE_H_
