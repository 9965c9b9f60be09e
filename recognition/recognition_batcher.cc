#include "recognition/recognition_batcher.h"

#include <algorithm>

namespace objmem {

RecognitionBatcher::RecognitionBatcher(const PerceptualMemory& memory,
                                       Options options)
    : memory_(memory), options_(options) {}

absl::StatusOr<RecognitionResult> RecognitionBatcher::Recognize(
    const ObjectView& view, int top_k) {
  Waiter self{{&view, top_k}, std::nullopt};
  std::unique_lock lock(mutex_);
  waiting_.push_back(&self);
  while (!self.result) {
    if (searching_) {
      answered_.wait(lock);
      continue;
    }
    // Lead a batch of the longest-waiting calls (this one may have to wait
    // for the next batch if more than max_batch are ahead of it).
    searching_ = true;
    const size_t count = std::min(options_.max_batch, waiting_.size());
    std::vector<Waiter*> batch(waiting_.begin(), waiting_.begin() + count);
    waiting_.erase(waiting_.begin(), waiting_.begin() + count);
    lock.unlock();
    std::vector<RecognitionQuery> queries;
    for (const Waiter* waiter : batch) queries.push_back(waiter->query);
    std::vector<absl::StatusOr<RecognitionResult>> results =
        memory_.RecognizeBatch(queries);
    lock.lock();
    for (size_t i = 0; i < count; ++i) batch[i]->result = std::move(results[i]);
    counts_.calls += count;
    ++counts_.searches;
    searching_ = false;
    answered_.notify_all();
  }
  return std::move(*self.result);
}

RecognitionBatcher::Counts RecognitionBatcher::counts() const {
  std::lock_guard lock(mutex_);
  return counts_;
}

}  // namespace objmem
