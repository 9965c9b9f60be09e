#ifndef OBJMEM_SERVER_REVIEW_COLLECTOR_H_
#define OBJMEM_SERVER_REVIEW_COLLECTOR_H_

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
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
  // Recognitions a second whose doubt is measured (searching
  // kDoubtNeighbours), a second's worth at once; the rest search the
  // caller's top_k only. A person reviews a few answers a minute, and a
  // fleet that answers thousands a second sees each object in many frames:
  // 200 a second keep the queue full while bounding what it costs a busy
  // server (BENCHMARKS.md, "Issue 45 §4").
  double samples_per_second = 200;
};
inline constexpr int kMaxReviewCapacity = 100'000;
// Candidates waiting to be offered: the most useful stay.
inline constexpr size_t kMaxPendingReviews = 256;

// The fleet's least certain answers, on their way to the review queue
// (storage::ReviewQueue): each recognition's doubt (DoubtOf) and each
// tracking frame's disagreeing tracks (TrackingSessions::DoubtfulTrack) are
// measured where they are answered, and one worth keeping (more useful than the
// least useful the queue keeps, once it is full) is copied, with its view, into
// a bounded set in RAM, one per key; a thread of the collector's own offers the
// set every write_interval in one transaction. A failed offer is dropped (the
// fleet's next answers replace it) and logged once until one succeeds.
//
// Thread-safe. Sample and Wanted cost an atomic each (a recognition not
// sampled, or not worth keeping, costs nothing more), Keep a copy under the
// collector's mutex; none waits on the database.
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
  // Whether this recognition's doubt is measured (within
  // samples_per_second; never when disabled). Lock-free.
  bool Sample();
  // Whether an answer this useful would be kept: cheap, so a caller builds
  // the entry and copies its view only then.
  bool Wanted(double usefulness) const;
  // Keeps an answer for the queue: its robot, reason, usefulness, key,
  // label, neighbours and view (the rest is the collector's or the
  // store's to set).
  void Keep(storage::ReviewEntry entry);
  // The neighbours as an entry keeps them.
  static std::vector<storage::ReviewNeighbour> NeighboursOf(
      const std::vector<Neighbour>& neighbours);
  // A recognition's entry, `robot` answered: reason, usefulness and key
  // from its doubt (DoubtOf, DoubtKey).
  static storage::ReviewEntry EntryOf(const std::string& robot,
                                      const RecognitionResult& result,
                                      const AnswerDoubt& doubt,
                                      PointCloud cloud);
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
  // Sample's schedule (GCRA): the steady-clock time, in nanoseconds, at
  // which the next sample is due.
  const int64_t sample_interval_ns_;
  std::atomic<int64_t> next_sample_ns_{0};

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
