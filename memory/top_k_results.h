#ifndef OBJMEM_MEMORY_TOP_K_RESULTS_H_
#define OBJMEM_MEMORY_TOP_K_RESULTS_H_

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace objmem {

// The k nearest rows measured so far, nearest first, and the threshold they
// set: the one collector of a search's results (FAISS's result handler).
// Ties go to the smaller key (the memory's instance id: the earlier-stored
// instance). A search offers every row it measures exactly and reads the
// threshold to rule rows out; no row it has not offered can enter once its
// lower bound exceeds threshold().
//
// Not thread-safe: one per query, on the thread that searches for it.
class TopKResults {
 public:
  struct Entry {
    float distance;
    int64_t key;
    uint32_t row;
    bool operator<(const Entry& other) const {
      return distance < other.distance ||
             (distance == other.distance && key < other.key);
    }
  };

  // `k` >= 1 (the memory checks a query's top_k).
  explicit TopKResults(size_t k) : k_(k) { entries_.reserve(k + 1); }

  // The k-th smallest distance offered so far; +infinity until k rows were.
  float threshold() const {
    return entries_.size() == k_ ? entries_.back().distance
                                 : std::numeric_limits<float>::infinity();
  }

  // Offers a measured row (each row once); returns whether it is now among
  // the k nearest.
  bool Offer(float distance, int64_t key, uint32_t row) {
    const Entry entry{distance, key, row};
    if (entries_.size() == k_ && !(entry < entries_.back())) return false;
    entries_.insert(std::upper_bound(entries_.begin(), entries_.end(), entry),
                    entry);
    if (entries_.size() > k_) entries_.pop_back();
    return true;
  }

  // Nearest first; at most k.
  std::span<const Entry> entries() const { return entries_; }

 private:
  const size_t k_;
  std::vector<Entry> entries_;  // sorted
};

}  // namespace objmem

#endif  // OBJMEM_MEMORY_TOP_K_RESULTS_H_
