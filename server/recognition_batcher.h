#ifndef OBJMEM_SERVER_RECOGNITION_BATCHER_H_
#define OBJMEM_SERVER_RECOGNITION_BATCHER_H_

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>

#include "absl/status/statusor.h"
#include "memory/perceptual_memory.h"

namespace objmem {

// Searches one memory for recognitions queued from any thread, in batches,
// on a thread of its own: every recognition queued while a search runs is
// answered by the next one, which reads a large memory from RAM once for
// all of them (alone, the scan of 100,000 instances is bound by memory
// bandwidth; batched, by arithmetic). A caller never blocks: a server's
// request threads describe clouds while the search runs, and a lone robot
// is searched for at once. Each answer is exactly what
// PerceptualMemory::Recognize would have returned.
//
// Thread-safe; the memory must outlive the batcher.
class RecognitionBatcher {
 public:
  struct Options {
    // Most queries searched in one pass.
    size_t max_batch = 64;
  };
  using Done = std::function<void(absl::StatusOr<RecognitionResult>)>;

  RecognitionBatcher(const PerceptualMemory& memory, Options options);
  // Answers everything queued, then stops.
  ~RecognitionBatcher();
  RecognitionBatcher(const RecognitionBatcher&) = delete;
  RecognitionBatcher& operator=(const RecognitionBatcher&) = delete;

  // Queues a recognition; `done` runs on the batcher's thread with what
  // PerceptualMemory::Recognize(view, top_k) returns. `view` must stay
  // valid until then. `done` must not throw, and should be quick: the next
  // batch waits for it.
  void Recognize(const ObjectView& view, int top_k, Done done);

  // Recognitions answered and searches run so far: their ratio is the mean
  // batch.
  struct Counts {
    uint64_t calls = 0;
    uint64_t searches = 0;
  };
  Counts counts() const;

 private:
  struct Pending {
    RecognitionQuery query;
    Done done;
  };
  void Run();

  const PerceptualMemory& memory_;
  const Options options_;
  mutable std::mutex mutex_;
  std::condition_variable queued_;
  std::deque<Pending> queue_;
  bool stopping_ = false;
  Counts counts_;
  std::thread searcher_;  // last: starts after everything it uses
};

}  // namespace objmem

#endif  // OBJMEM_SERVER_RECOGNITION_BATCHER_H_
