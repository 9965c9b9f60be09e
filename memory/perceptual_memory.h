#ifndef OBJMEM_MEMORY_PERCEPTUAL_MEMORY_H_
#define OBJMEM_MEMORY_PERCEPTUAL_MEMORY_H_

// The memory room: the perceptual memory (the paper's instance-based
// learning), its exact nearest-neighbour search and the concurrency it
// needs. It may use the recognition room only.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <thread>
#include <unordered_map>
#include <utility>
#include <vector>

#include "absl/container/btree_map.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "memory/ball_index.h"
#include "memory/instance.h"
#include "memory/memory_search.h"
#include "memory/quantized_l1_index.h"
#include "memory/row_blocks.h"
#include "memory/search_parameters.h"
#include "memory/top_k_results.h"
#include "memory/writer_preferring_mutex.h"
#include "recognition/object_view.h"
#include "recognition/recognition_options.h"

namespace objmem {

struct Neighbour {
  InstanceId id = 0;
  std::string label;
  float distance = 0;
};

struct RecognitionResult {
  // False when the memory is empty or the nearest distance exceeds the
  // configured unknown threshold; label is then empty.
  bool known = false;
  std::string label;
  float distance = 0;                 // to the nearest instance
  std::vector<Neighbour> neighbours;  // nearest first, at most top_k
};

struct CategorySummary {
  std::string name;
  size_t instance_count = 0;
  // The robots whose teaching or correcting stored its instances, sorted.
  std::vector<std::string> robots;
};

// One view to recognize in a batch: its top_k nearest among the instances
// its parameters admit.
struct RecognitionQuery {
  RecognitionQuery() = default;
  RecognitionQuery(const ObjectView* view, int top_k = kDefaultNeighbours,
                   SearchParameters parameters = {})
      : view(view), top_k(top_k), parameters(std::move(parameters)) {}

  const ObjectView* view = nullptr;
  int top_k = kDefaultNeighbours;
  SearchParameters parameters;
};

// How a PerceptualMemory's background upkeep shares the writer lock: each
// hold adds at most `rows` rows to the new grouping (or moves as many to
// their place in ball order) and lasts at most about `hold`, but handles
// one row at least (so a zero still progresses), then the lock is left
// free for `pause`.
struct RegroupPace {
  size_t rows = 1024;
  std::chrono::microseconds hold{2000};
  std::chrono::microseconds pause{2000};
};

// An instance-based perceptual memory: categories, each a set of stored
// instances, recognized by the nearest neighbour under the configured
// weighted distance (the paper's IBL). Where that distance is a metric
// (BallIndex::Applies: Manhattan, Euclidean, Gower) the rows are grouped
// into balls, and a search reads only the balls that can hold a nearest
// instance; the answers are a full scan's. Other distances scan every row.
// Deletions can leave many balls of a few rows each (BallIndex::Degraded):
// then a new grouping is grown beside the one in use, on a thread of the
// memory's own, a few rows per hold of the writer lock (RegroupPace), and
// replaces it once it holds every row. A search reads a ball's members
// fastest where their rows lie side by side (EndBulkInsert numbers them
// so); rows stored later are appended, and a regrouping's new balls have
// them scattered, so once a quarter of the rows came since the last
// numbering (or a regrouping ends), the same thread numbers them anew,
// ball by ball, at the same pace, but ending a hold as soon as a writer
// waits (a Teach's apply waits one row's move at most): two rows trade
// numbers in every per-row array at once. Searches stay exact throughout.
//
// GOOD's and a colour histogram's values, under Manhattan or Gower, are
// kept by their byte indexes (QuantizedL1Index) alone: the coarse codes
// that rule out most rows, the codes that bound every distance, and what
// rebuilds each exact float from its code (about 0.5 byte a value for counts
// over a view's points). A row then costs about 2.1 KB, where its floats
// alone took 4.7 KB.
//
// Thread-safe: any number of concurrent readers (Recognize, GetInstance,
// Categories, ...) share a reader lock; writers take it exclusively. Teach,
// Correct, DeleteInstance and the upkeep's steps (RegroupPace) hold it for
// work bounded by a ball's size or the pace, Insert for its batch, never the
// memory's. Two hold it longer: ForgetCategory, for every row of the category
// at once (each a DeleteInstance's work: readers never see half a category; 5
// ms for 5,000 rows of 100,000, 75-87 ms for 50,000 of a million, in
// search_benchmark's BM_ForgetCategory), and
// EndBulkInsert, for the whole grouping (seconds at a million: before
// serving). A server forgets a category as its store's log does, one
// DeleteInstance per instance (WritePipeline), so a served reader waits
// for one row's removal at most, and may see a category partly removed
// while the forget is applied.
class PerceptualMemory {
 public:
  // InvalidArgument when the options are invalid.
  static absl::StatusOr<std::unique_ptr<PerceptualMemory>> Create(
      const RecognitionOptions& options, RegroupPace pace = {});

  // Stops a regrouping in progress.
  ~PerceptualMemory();
  PerceptualMemory(const PerceptualMemory&) = delete;
  PerceptualMemory& operator=(const PerceptualMemory&) = delete;

  const RecognitionOptions& options() const { return options_; }

  // Stores `view` under `label` as a new instance and returns its id (one
  // more than the largest id ever stored). InvalidArgument for a bad label
  // or a view whose size differs from the descriptor's, that is not finite,
  // or whose mean HSV hue is outside [0, 360] (UsesHsvEquation).
  absl::StatusOr<InstanceId> Teach(std::string_view label, ObjectView view,
                                   Provenance provenance);
  // The same, recording the instance as a correction.
  absl::StatusOr<InstanceId> Correct(std::string_view label, ObjectView view,
                                     Provenance provenance);

  // Whether Teach / Insert would accept this label and view (InvalidArgument
  // naming the problem otherwise). Lets a caller check before it persists.
  absl::Status Validate(std::string_view label, const ObjectView& view) const;

  // Stores instances with their own ids: ids a durable store gave (the
  // server's memories take every id from their store, which replicas
  // share). All or none: AlreadyExists if an id is taken or comes twice;
  // InvalidArgument as for Teach; each error names its instance. Teach and
  // Correct, for a memory without a store, give ids above every id
  // inserted so far. The writer lock is held for the whole batch, its
  // values copied on every core (WorkerPool): give a serving memory one
  // instance at a time, and a bulk load (BeginBulkInsert) thousands.
  absl::Status Insert(std::span<const Instance> instances);

  // Loading a stored memory: between these two calls Insert, Teach and
  // Correct leave the rows out of the balls, and EndBulkInsert groups every
  // row in one pass (O(n log n) distances, where one insert at a time costs
  // one distance per ball; with a byte index, O(n log n) sums of byte codes
  // and one distance per row). It then numbers the rows anew, ball by ball,
  // so that a ball's members lie side by side in every per-row array and a
  // search reads them in sequence, not scattered (rows stored later are
  // appended, and numbered anew in the background: see the class
  // comment). Searches in between
  // stay exact: they read every row. EndBulkInsert holds the writer lock
  // throughout (seconds at a million instances): call it before serving.
  void BeginBulkInsert();
  void EndBulkInsert();

  // NotFound if there is no such instance.
  absl::Status DeleteInstance(InstanceId id);

  // Deletes every instance of the category, in one hold of the writer lock
  // (see the class comment), and returns how many there were. NotFound if
  // the category has no instance.
  absl::StatusOr<size_t> ForgetCategory(std::string_view label);

  // The top_k nearest instances to `view` among those `parameters` admit,
  // exactly (ties: the earlier-stored instance, the smaller id, first).
  // InvalidArgument for top_k outside [1, kMaxNeighbours] or a view of the
  // wrong size; a memory with no admitted instance answers unknown with no
  // neighbours. What the search read is added to `stats` when given.
  absl::StatusOr<RecognitionResult> Recognize(
      const ObjectView& view, int top_k = kDefaultNeighbours,
      const SearchParameters& parameters = {},
      SearchStats* stats = nullptr) const;

  // The distance to the instance nearest `view` (Recognize's first
  // neighbour), nullopt when the memory has none; Recognize's errors.
  absl::StatusOr<std::optional<float>> NearestDistance(
      const ObjectView& view) const;

  // Recognize for each query, answered together, the queries spread over
  // the cores, each searched on one thread. Each result is what Recognize
  // would return for its query alone; `stats`, when given, gets their sum.
  std::vector<absl::StatusOr<RecognitionResult>> RecognizeBatch(
      std::span<const RecognitionQuery> queries,
      SearchStats* stats = nullptr) const;

  // NotFound if there is no such instance.
  absl::StatusOr<Instance> GetInstance(InstanceId id) const;

  // Categories with at least one instance, sorted by name.
  std::vector<CategorySummary> Categories() const;

  size_t size() const;

  // RAM held by the descriptors: the float rows, the byte indexes (with
  // the exact values they keep) and the balls.
  size_t DescriptorBytes() const;

  // The balls searched (0 for a distance that is not a metric), whether a
  // regrouping is growing new ones, how many regroupings have replaced
  // the balls so far, and the same for the background numbering.
  struct BallStats {
    size_t balls = 0;
    bool regrouping = false;
    uint64_t regroupings = 0;
    bool renumbering = false;
    uint64_t renumberings = 0;
  };
  BallStats Balls() const;
  // How many balls have their members' rows side by side (consecutive
  // numbers): every ball's right after EndBulkInsert or a numbering with no
  // write in between. O(rows), under the reader lock: for tests and
  // benchmarks.
  size_t BallsInRowOrder() const;

 private:
  PerceptualMemory(const RecognitionOptions& options, RegroupPace pace);

  absl::Status ValidateView(const ObjectView& view) const;
  // A fresh id, larger than every id stored so far (for Teach and Correct).
  InstanceId AllocateId();
  // Ids below `next` are never allocated.
  void ReserveIdsBelow(InstanceId next);
  absl::StatusOr<InstanceId> Store(std::string_view label, ObjectView view,
                                   Provenance provenance);
  // Appends rows; the caller holds the writer lock and validated the input.
  // The values are copied: the caller frees `instances` after the lock, so
  // that no free (which can return whole heaps to the kernel, milliseconds)
  // happens under it.
  void AppendLocked(std::span<const Instance> instances);
  // Rows fewer than this are validated and copied on the calling thread
  // (WorkerPool::ParallelFor's serial_below): a serving memory's one insert
  // never waits for the pool.
  static constexpr size_t kParallelRows = 64;
  void RemoveRowLocked(size_t row);
  // Puts row order[i] at row i in every per-row array (`order` a
  // permutation of the rows); the caller holds the writer lock and
  // renumbers the balls itself.
  void PermuteRowsLocked(std::span<const uint32_t> order);
  // Rows a and b trade numbers in every per-row array and the balls; the
  // caller holds the writer lock, and no regrouping runs.
  void SwapRowsLocked(uint32_t a, uint32_t b);
  // Row `row`'s descriptors, and every row's for the balls; the caller
  // holds a lock (the writer lock for the balls' upkeep). An indexed term
  // is rebuilt into a buffer of the calling thread's: the values stay valid
  // until its next call.
  RowValues RowLocked(uint32_t row) const;
  BallIndex::RowSource RowsLocked() const;
  // For a bulk grouping where a byte index bounds the shape: D estimated
  // from the rows' codes, so that grouping rebuilds no row but the ones it
  // measures exactly at the end. Null otherwise. The caller holds a lock.
  BallIndex::Estimate EstimateLocked() const;
  // Whether the balls hold every row and searches read them: where the
  // distance is a metric, except during a bulk insert. The caller holds a
  // lock.
  bool BallsInUseLocked() const { return balls_ && !bulk_inserting_; }
  // The rows as a search reads them; the caller holds a lock for as long as
  // it searches them.
  SearchRows SearchRowsLocked() const;
  // The rows `parameters` admit (null: every row); the caller holds a lock
  // for as long as it uses the filter.
  RowFilter FilterLocked(const SearchParameters& parameters) const;
  // A search's results as a recognition; the caller holds a lock.
  RecognitionResult ResultLocked(const TopKResults& found) const;
  // Starts a regrouping if the balls are degraded and none runs (it ends
  // a numbering in progress, which it would undo); the caller holds the
  // writer lock.
  void RegroupIfDegradedLocked();
  // Starts a numbering if a quarter of the rows came since the last one
  // and neither it nor a regrouping runs; the caller holds the writer lock.
  void RenumberIfScatteredLocked();
  // Wakes the upkeep thread, starting it the first time; the caller holds
  // the writer lock.
  void WakeUpkeepLocked();
  // The upkeep thread: waits for a regrouping or a numbering, then runs
  // its steps.
  void UpkeepLoop();
  // One hold of the writer lock for the regrouping, else the numbering.
  // False when neither is left to do.
  bool UpkeepStep();
  // A step of each; the caller holds the writer lock.
  bool RegroupStepLocked(std::unique_ptr<BallIndex>& replaced);
  bool RenumberStepLocked();
  // Memories smaller than this are not numbered in the background: their
  // rows fit the caches anyway.
  static constexpr size_t kRenumberMinRows = 4096;

  const RecognitionOptions options_;
  const size_t dimension_;        // of the shape descriptor
  const size_t color_dimension_;  // of the colour descriptor

  mutable WriterPreferringMutex mutex_;
  // A row's provenance as kept: its robot by number (robot_names_).
  struct RowProvenance {
    int64_t unix_micros = 0;
    uint32_t robot = 0;
    LearningEvent event = LearningEvent::kTeach;
  };
  // The descriptors by row (none for a term an index keeps), and the rows'
  // attributes; none moves when the memory grows (RowBlocks, ValueBlocks,
  // a B-tree: no append copies or rehashes them all under the writer lock,
  // as a vector's or a deque's growth would). Deletion moves the last row
  // into the hole.
  RowBlocks<float> shapes_;
  RowBlocks<float> colors_;
  ValueBlocks<uint32_t> category_of_row_;
  ValueBlocks<InstanceId> id_of_row_;
  ValueBlocks<RowProvenance> provenance_of_row_;
  absl::btree_map<InstanceId, size_t> row_of_id_;
  // Every robot id ever stored, and its number.
  std::vector<std::string> robot_names_;
  std::unordered_map<std::string, uint32_t> robot_index_;
  // For GOOD under Manhattan or Gower: the byte-per-value copy that bounds
  // every distance, so a recognition reads a quarter of the data and
  // measures exactly only the rows that can win; it keeps their exact
  // values too.
  std::unique_ptr<QuantizedL1Index> l1_index_;
  // With it, for a colour histogram: the same for the colour term.
  std::unique_ptr<QuantizedL1Index> color_index_;
  // Where the distance is a metric: every row in one ball, except between
  // BeginBulkInsert and EndBulkInsert (bulk_inserting_).
  std::unique_ptr<BallIndex> balls_;
  bool bulk_inserting_ = false;
  // A regrouping in progress: the balls that will replace balls_, which
  // hold exactly the rows [0, regrouped_rows_) as they are now (a row
  // moved below that number by a deletion is added again), and the
  // regroupings done.
  std::unique_ptr<BallIndex> regrouped_;
  size_t regrouped_rows_ = 0;
  uint64_t regroupings_ = 0;
  // The numbering: rows stored since the last one began, and one in
  // progress, which has given rows [0, renumber_row_) to the members of
  // the balls before renumber_ball_ and of its first renumber_member_, in
  // their order (as far as writes since let it), and how many ended.
  size_t appended_since_numbering_ = 0;
  bool renumbering_ = false;
  size_t renumber_ball_ = 0;
  size_t renumber_member_ = 0;
  size_t renumber_row_ = 0;
  uint64_t renumberings_ = 0;
  const RegroupPace pace_;
  // The upkeep thread: started with the first regrouping or numbering,
  // woken by upkeep_wanted_, stopped by the destructor.
  std::mutex upkeep_mutex_;
  std::condition_variable upkeep_cv_;
  bool upkeep_wanted_ = false;
  bool stopping_ = false;
  std::thread upkeeper_;
  // Category names ever used, their index, and their current instances:
  // how many, and how many each robot stored.
  struct CategoryTally {
    size_t instances = 0;
    std::map<std::string, size_t> robots;
  };
  std::vector<std::string> category_names_;
  std::vector<CategoryTally> category_tallies_;
  std::unordered_map<std::string, uint32_t> category_index_;
  std::atomic<InstanceId> next_id_{1};
};

}  // namespace objmem

#endif  // OBJMEM_MEMORY_PERCEPTUAL_MEMORY_H_
