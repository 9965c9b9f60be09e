#include "server/recognition_batcher.h"

#include <algorithm>
#include <vector>

namespace objmem {

RecognitionBatcher::RecognitionBatcher(const PerceptualMemory& memory,
                                       Options options)
    : memory_(memory), options_(options), searcher_([this] { Run(); }) {}

RecognitionBatcher::~RecognitionBatcher() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  queued_.notify_one();
  searcher_.join();
}

void RecognitionBatcher::Recognize(const ObjectView& view, int top_k,
                                   Done done) {
  {
    std::lock_guard lock(mutex_);
    queue_.push_back({RecognitionQuery{&view, top_k}, std::move(done)});
  }
  queued_.notify_one();
}

void RecognitionBatcher::Run() {
  std::vector<Pending> batch;
  std::vector<RecognitionQuery> queries;
  std::unique_lock lock(mutex_);
  while (true) {
    queued_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stopping, nothing left to answer
    const size_t count = std::min(options_.max_batch, queue_.size());
    batch.assign(std::make_move_iterator(queue_.begin()),
                 std::make_move_iterator(queue_.begin() + count));
    queue_.erase(queue_.begin(), queue_.begin() + count);
    counts_.calls += count;
    ++counts_.searches;
    lock.unlock();
    queries.clear();
    for (const Pending& pending : batch) queries.push_back(pending.query);
    std::vector<absl::StatusOr<RecognitionResult>> results =
        memory_.RecognizeBatch(queries);
    for (size_t i = 0; i < count; ++i) batch[i].done(std::move(results[i]));
    batch.clear();
    lock.lock();
  }
}

RecognitionBatcher::Counts RecognitionBatcher::counts() const {
  std::lock_guard lock(mutex_);
  return counts_;
}

}  // namespace objmem
