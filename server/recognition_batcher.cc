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
  const RecognitionQuery query{&view, top_k};
  {
    std::unique_lock lock(mutex_);
    if (!queue_.empty() || searching_ ||
        searching_on_callers_ >= options_.max_on_callers) {
      queue_.push_back({query, std::move(done)});
      lock.unlock();
      queued_.notify_one();
      return;
    }
    ++searching_on_callers_;
    ++counts_.calls;
    ++counts_.searches;
    ++counts_.on_caller;
  }
  absl::StatusOr<RecognitionResult> result =
      std::move(memory_.RecognizeBatch({&query, 1}).front());
  {
    std::lock_guard lock(mutex_);
    --searching_on_callers_;
  }
  done(std::move(result));
}

void RecognitionBatcher::RecognizeEach(std::span<const ObjectView* const> views,
                                       int top_k, DoneEach done) {
  if (views.empty()) return;
  auto shared = std::make_shared<DoneEach>(std::move(done));
  {
    std::lock_guard lock(mutex_);
    for (size_t i = 0; i < views.size(); ++i) {
      queue_.push_back({RecognitionQuery{views[i], top_k},
                        [shared, i](absl::StatusOr<RecognitionResult> result) {
                          (*shared)(i, std::move(result));
                        }});
    }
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
    searching_ = true;
    lock.unlock();
    queries.clear();
    for (const Pending& pending : batch) queries.push_back(pending.query);
    std::vector<absl::StatusOr<RecognitionResult>> results =
        memory_.RecognizeBatch(queries);
    for (size_t i = 0; i < count; ++i) batch[i].done(std::move(results[i]));
    batch.clear();
    lock.lock();
    searching_ = false;
  }
}

RecognitionBatcher::Counts RecognitionBatcher::counts() const {
  std::lock_guard lock(mutex_);
  return counts_;
}

}  // namespace objmem
