#ifndef OBJMEM_SERVER_REVIEW_COLLECTOR_H_
#define OBJMEM_SERVER_REVIEW_COLLECTOR_H_

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/status.h"
#include "memory/answer_doubt.h"
#include "storage/review_queue.h"

namespace objmem::server {

// How many answers the review queue keeps and how often it is written
// (server flags).
struct ReviewOptions {
  // Pending entries kept (and as many answered): a day's reviewing for one
  // person at a few seconds an entry. 0 keeps none (and searches no more
  // neighbours than a call asks for).
  int capacity = 1000;
  // The longest a candidate waits in RAM before it is offered.
  std::chrono::milliseconds write_interval{1000};
};
inline constexpr int kMaxReviewCapacity = 100'000;
// Candidates waiting to be offered: the most useful stay.
inline constexpr size_t kMaxPendingReviews = 256;

// The fleet's least certain answers, on their way to the review queue
// (storage::ReviewQueue): each recognition's doubt (DoubtOf) is measured
// where it is answered, and one worth keeping (more useful than the least
// useful the queue keeps, once it is full) is copied, with its view, into a
// bounded set in RAM, one per key; a thread of the collector's own offers
// the set every write_interval in one transaction. A failed offer is
// dropped (the fleet's next answers replace it) and logged once until one
// succeeds.
//
// Thread-safe. Consider costs an atomic read for an answer not worth
// keeping, and never waits on the database.
class ReviewCollector {
 public:
  // Starts the offering thread; `queue` must outlive the collector.
  ReviewCollector(storage::ReviewQueue& queue, ReviewOptions options,
                  std::string replica_id);
  // Offers what is pending (once), then stops.
  ~ReviewCollector();
  ReviewCollector(const ReviewCollector&) = delete;
  ReviewCollector& operator=(const ReviewCollector&) = delete;

  bool enabled() const { return options_.capacity > 0; }
  // Whether an answer of this doubt would be kept: cheap, so a caller
  // copies the view only then.
  bool Wanted(const AnswerDoubt& doubt) const;
  // Keeps an answer's doubt, neighbours and view for the queue.
  void Keep(const std::string& robot, const RecognitionResult& result,
            const AnswerDoubt& doubt, PointCloud cloud);
  // Offers what is pending; the offer's error (nothing kept of it).
  absl::Status Flush();

 private:
  void Run();

  storage::ReviewQueue& queue_;
  const ReviewOptions options_;
  const std::string replica_id_;
  // The usefulness a candidate needs: the queue's least useful once full,
  // or the pending set's once full.
  std::atomic<double> needed_{0};

  std::mutex mutex_;  // everything below but writing_
  std::vector<storage::ReviewEntry> pending_;
  double queue_needs_ = 0;  // the last offer's answer
  bool failure_reported_ = false;
  bool stopping_ = false;
  std::condition_variable stop_;

  std::mutex writing_;  // one Flush at a time
  std::thread thread_;  // last: starts once the rest is built
};

}  // namespace objmem::server

#endif  // OBJMEM_SERVER_REVIEW_COLLECTOR_H_
