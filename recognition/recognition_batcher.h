#ifndef OBJMEM_RECOGNITION_RECOGNITION_BATCHER_H_
#define OBJMEM_RECOGNITION_RECOGNITION_BATCHER_H_

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <optional>
#include <vector>

#include "absl/status/statusor.h"
#include "recognition/perceptual_memory.h"

namespace objmem {

// Answers concurrent Recognize calls on one memory together. A call that
// arrives while a search runs waits and joins the next batch, which one of
// the waiting callers searches for all of them (flat combining), so a large
// memory is read from RAM (or, for a small one, from the shared cache) once
// per batch rather than once per robot: alone, the scan of 100,000
// instances is bound by memory bandwidth; batched, by arithmetic. A call
// that finds nobody searching searches at once, so a lone robot waits for
// nobody. Each caller gets exactly what PerceptualMemory::Recognize would
// have answered.
//
// Thread-safe; the memory must outlive the batcher.
class RecognitionBatcher {
 public:
  struct Options {
    // Most queries searched in one pass.
    size_t max_batch = 64;
  };

  RecognitionBatcher(const PerceptualMemory& memory, Options options);
  RecognitionBatcher(const RecognitionBatcher&) = delete;
  RecognitionBatcher& operator=(const RecognitionBatcher&) = delete;

  // As PerceptualMemory::Recognize.
  absl::StatusOr<RecognitionResult> Recognize(const ObjectView& view,
                                              int top_k);

  // Calls answered and searches run so far: their ratio is the mean batch.
  struct Counts {
    uint64_t calls = 0;
    uint64_t searches = 0;
  };
  Counts counts() const;

 private:
  struct Waiter {
    RecognitionQuery query;
    std::optional<absl::StatusOr<RecognitionResult>> result;
  };

  const PerceptualMemory& memory_;
  const Options options_;
  mutable std::mutex mutex_;
  std::condition_variable answered_;
  std::vector<Waiter*> waiting_;
  bool searching_ = false;
  Counts counts_;
};

}  // namespace objmem

#endif  // OBJMEM_RECOGNITION_RECOGNITION_BATCHER_H_
