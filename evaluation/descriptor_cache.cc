#include "evaluation/descriptor_cache.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>

#include "absl/strings/str_cat.h"
#include "memory/worker_pool.h"
#include "recognition/recognition_options.h"

namespace objmem {
namespace {

namespace fs = std::filesystem;

uint64_t Fnv1a(std::string_view bytes, uint64_t hash = 1469598103934665603ull) {
  for (unsigned char c : bytes) hash = (hash ^ c) * 1099511628211ull;
  return hash;
}

}  // namespace

std::string DescriptorCache::DefaultDirectory() {
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  const char* home = std::getenv("HOME");
  const std::string base =
      xdg ? xdg : (home ? std::string(home) + "/.cache" : "/tmp");
  return base + "/objmem/descriptors";
}

absl::StatusOr<std::vector<std::vector<float>>> DescriptorCache::Describe(
    const EvaluationDataset& dataset, const ShapeDescriptorOptions& shape,
    const Progress& progress) const {
  RecognitionOptions for_key;
  for_key.shape = shape;
  const std::string key = DescribeRecognitionOptions(for_key);
  const fs::path dir = fs::path(directory_) / absl::StrCat(Fnv1a(key));
  std::error_code ignored;
  fs::create_directories(dir, ignored);
  const size_t size = static_cast<size_t>(ShapeDescriptorSize(shape));
  std::vector<std::vector<float>> shapes(dataset.clouds.size());
  std::mutex mutex;  // guards failure and done
  absl::Status failure;
  size_t done = 0;
  WorkerPool::Shared().ParallelFor(dataset.clouds.size(), [&](size_t v) {
    std::ifstream in(dataset.files[v], std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), {});
    const fs::path file = dir / absl::StrCat(Fnv1a(bytes), ".f32");
    std::ifstream cached(file, std::ios::binary);
    std::vector<float> values(size);
    if (cached.read(reinterpret_cast<char*>(values.data()),
                    size * sizeof(float)) &&
        cached.peek() == EOF) {
      shapes[v] = std::move(values);
    } else {
      absl::StatusOr<std::vector<float>> computed =
          ComputeShapeDescriptor(dataset.clouds[v], shape);
      if (!computed.ok()) {
        std::lock_guard lock(mutex);
        failure = absl::InvalidArgumentError(
            absl::StrCat(dataset.files[v], ": ", computed.status().message()));
        return;
      }
      const fs::path partial = absl::StrCat(file.string(), ".tmp", v);
      std::ofstream(partial, std::ios::binary)
          .write(reinterpret_cast<const char*>(computed->data()),
                 computed->size() * sizeof(float));
      std::error_code error;
      fs::rename(partial, file, error);  // atomic: never half a file
      shapes[v] = *std::move(computed);
    }
    std::lock_guard lock(mutex);
    ++done;
    if (progress) progress(done, dataset.clouds.size());
  });
  if (!failure.ok()) return failure;
  return shapes;
}

}  // namespace objmem
