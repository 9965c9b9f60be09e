#ifndef OBJMEM_SERVER_RECOGNITION_BATCHER_H_
#define OBJMEM_SERVER_RECOGNITION_BATCHER_H_

#include <algorithm>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <span>
#include <thread>

#include "absl/status/statusor.h"
#include "memory/perceptual_memory.h"

namespace objmem {

// Searches one memory for recognitions asked from any thread. When no batch
// is forming (nothing queued, no batch searching) and fewer than
// max_on_callers callers are searching, a recognition is searched at once
// on the caller's own thread, with no hand-off. Otherwise it is queued, and
// the batcher's thread takes everything queued as one batch, whose queries
// PerceptualMemory::RecognizeBatch spreads over the cores, each searched
// alone on one thread (the balls make each query read other rows, so a
// batch shares no reads). What the batcher gives is the bound: however many
// robots ask at once, at most max_on_callers callers' threads (one a core)
// and one batch search, so a burst queues here instead of taking every
// request thread, and request threads keep describing clouds meanwhile.
// Each answer is exactly what PerceptualMemory::Recognize would have
// returned.
//
// Thread-safe; the memory must outlive the batcher, and the batcher every
// call of Recognize.
class RecognitionBatcher {
 public:
  struct Options {
    // Most queries searched in one pass.
    size_t max_batch = 64;
    // Callers' threads searching at once before a recognition is queued:
    // one a core, so that a search waits for no core while callers search
    // (one in all cost 10 % more server CPU a recognition than one a core
    // on two cores, in hand-offs: BENCHMARKS.md, "Issue 42 §6"). 0: every
    // recognition is queued.
    size_t max_on_callers =
        std::max<size_t>(1, std::thread::hardware_concurrency());
  };
  using Done = std::function<void(absl::StatusOr<RecognitionResult>)>;

  RecognitionBatcher(const PerceptualMemory& memory, Options options);
  // Answers everything queued, then stops.
  ~RecognitionBatcher();
  RecognitionBatcher(const RecognitionBatcher&) = delete;
  RecognitionBatcher& operator=(const RecognitionBatcher&) = delete;

  // Recognizes `view`; `done` gets what PerceptualMemory::Recognize(view,
  // top_k) returns: on the calling thread, before this returns, when it is
  // searched there (see above); else on the batcher's thread. `view` must
  // stay valid until then. `done` must not throw, and should be quick on
  // the batcher's thread: the next batch waits for it.
  void Recognize(const ObjectView& view, int top_k, Done done);

  // Recognizes each of `views` (a frame's objects) with `top_k`: all are
  // queued at once, so that one batch spreads them over the cores, and
  // done(i, result) runs for views[i] on the batcher's thread. Each view
  // must stay valid until its done; `done` as above.
  using DoneEach =
      std::function<void(size_t, absl::StatusOr<RecognitionResult>)>;
  void RecognizeEach(std::span<const ObjectView* const> views, int top_k,
                     DoneEach done);

  // Recognitions answered and searches run so far (their ratio is the mean
  // batch), and how many of those were searched on their caller's thread.
  struct Counts {
    uint64_t calls = 0;
    uint64_t searches = 0;
    uint64_t on_caller = 0;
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
  bool searching_ = false;           // the batcher's thread, on a batch
  size_t searching_on_callers_ = 0;  // callers' threads, each on its search
  bool stopping_ = false;
  Counts counts_;
  std::thread searcher_;  // last: starts after everything it uses
};

}  // namespace objmem

#endif  // OBJMEM_SERVER_RECOGNITION_BATCHER_H_
