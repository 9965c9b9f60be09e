#ifndef OBJMEM_MEMORY_ROW_BLOCKS_H_
#define OBJMEM_MEMORY_ROW_BLOCKS_H_

#include <sys/mman.h>

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace objmem {

// Rows of `width` values (each padded with zeros to `stride`) in blocks
// that never move: block b holds kFirstBlockRows·2^b rows up to
// kMaxBlockRows, then kMaxBlockRows each. An append that fills the last
// block allocates the next one; nothing stored is copied, so a write to a
// memory of any size costs O(stride), where one contiguous array would
// copy every row when it doubles (seconds at a million rows, under the
// writer lock). A small memory holds small blocks. Blocks start on 64-byte
// lines.
//
// Not thread-safe on its own: the owning memory's lock guards it.
template <typename T>
class RowBlocks {
 public:
  static constexpr size_t kFirstBlockRows = 64;
  static constexpr size_t kMaxBlockRows = 16384;

  explicit RowBlocks(size_t width, size_t stride = 0)
      : width_(width), stride_(std::max(width, stride)) {}

  size_t size() const { return size_; }
  size_t width() const { return width_; }
  size_t stride() const { return stride_; }
  // RAM held by the blocks.
  size_t bytes() const { return capacity_ * stride_ * sizeof(T); }

  const T* Row(size_t row) const {
    const auto [block, offset] = Locate(row);
    return blocks_[block].get() + offset * stride_;
  }
  T* Row(size_t row) {
    const auto [block, offset] = Locate(row);
    return blocks_[block].get() + offset * stride_;
  }
  std::span<const T> View(size_t row) const { return {Row(row), width_}; }

  // A new last row: the first `width` of `values`, then zeros to the stride.
  // Returns it, for the caller to fill further.
  T* Append(std::span<const T> values) {
    Grow(1);
    return Fill(size_ - 1, values);
  }

  // `rows` new last rows whose values are unset until Fill sets them. Their
  // Fill calls may run on several threads at once, while nothing else
  // touches the blocks.
  void Grow(size_t rows) {
    while (size_ + rows > capacity_) {
      const size_t block_rows = BlockRows(blocks_.size());
      blocks_.push_back(Allocate(block_rows * stride_));
      capacity_ += block_rows;
    }
    size_ += rows;
  }
  // Sets row `row` as Append would have, and returns it.
  T* Fill(size_t row, std::span<const T> values) {
    T* out = Row(row);
    const size_t n = std::min(values.size(), width_);
    std::copy_n(values.begin(), n, out);
    std::fill(out + n, out + stride_, T{});
    return out;
  }

  // Puts the row numbered order[i] at row i, for each i: `order` is a
  // permutation of [0, size()). In place, through one spare row: each
  // cycle of the permutation moves its rows one step along.
  void Permute(std::span<const uint32_t> order) {
    if (stride_ == 0) return;
    std::vector<bool> placed(size_);
    std::vector<T> spare(stride_);
    for (size_t start = 0; start < size_; ++start) {
      if (placed[start] || order[start] == start) continue;
      std::copy_n(Row(start), stride_, spare.begin());
      size_t to = start;
      for (;;) {
        placed[to] = true;
        const size_t from = order[to];
        if (from == start) break;
        std::copy_n(Row(from), stride_, Row(to));
        to = from;
      }
      std::copy_n(spare.begin(), stride_, Row(to));
    }
  }

  // Rows a and b trade places.
  void SwapRows(size_t a, size_t b) {
    std::swap_ranges(Row(a), Row(a) + stride_, Row(b));
  }

  // Moves the last row into `row` (as the memory does with its rows) and
  // drops the last. One emptied block is kept (a memory that shrinks and
  // grows around a block's edge allocates nothing), a second is freed.
  void RemoveRow(size_t row) {
    const size_t last = size_ - 1;
    if (row != last) std::copy_n(Row(last), stride_, Row(row));
    --size_;
    const size_t n = blocks_.size();
    if (n >= 2 && size_ <= capacity_ - BlockRows(n - 1) - BlockRows(n - 2)) {
      capacity_ -= BlockRows(n - 1);
      blocks_.pop_back();
    }
  }

 private:
  struct Free {
    void operator()(T* p) const {
      ::operator delete[](p, std::align_val_t(kAlignment));
    }
  };
  static constexpr size_t kAlignment = 64;
  // Rows in the geometric blocks, before the first of kMaxBlockRows.
  static constexpr size_t kGrowingBlocks =
      std::countr_zero(kMaxBlockRows / kFirstBlockRows);
  static constexpr size_t kGrowingRows =
      kFirstBlockRows * ((size_t{1} << kGrowingBlocks) - 1);

  static size_t BlockRows(size_t block) {
    return block < kGrowingBlocks ? kFirstBlockRows << block : kMaxBlockRows;
  }
  // A large block asks the kernel for transparent huge pages over the
  // whole 2 MB pages it spans (madvise, the kernel's opt-in mode): its
  // first touch then faults once per 2 MB instead of once per 4 KB. That
  // first touch was most of a start-up's time (a million rows fill 6 GB),
  // and a virtual machine's page faults are slow. Where none is free the
  // kernel compacts or falls back to small pages; the block is the same.
  static std::unique_ptr<T[], Free> Allocate(size_t values) {
    const size_t bytes = values * sizeof(T);
    T* block =
        static_cast<T*>(::operator new[](bytes, std::align_val_t(kAlignment)));
    constexpr uintptr_t kHugePage = uintptr_t{2} << 20;
    const auto start = reinterpret_cast<uintptr_t>(block);
    const uintptr_t first = (start + kHugePage - 1) & ~(kHugePage - 1);
    const uintptr_t end = (start + bytes) & ~(kHugePage - 1);
    if (end > first) {
      // Advice only: a kernel without huge pages refuses it, harmlessly.
      (void)madvise(reinterpret_cast<void*>(first), end - first, MADV_HUGEPAGE);
    }
    return std::unique_ptr<T[], Free>(block);
  }
  // Row `row`'s block and its place in it.
  static std::pair<size_t, size_t> Locate(size_t row) {
    if (row < kGrowingRows) {
      // Block b starts at kFirstBlockRows·(2^b − 1).
      const size_t block = std::bit_width(row / kFirstBlockRows + 1) - 1;
      return {block, row - kFirstBlockRows * ((size_t{1} << block) - 1)};
    }
    const size_t past = row - kGrowingRows;
    return {kGrowingBlocks + past / kMaxBlockRows, past % kMaxBlockRows};
  }

  size_t width_;
  size_t stride_;
  size_t size_ = 0;
  size_t capacity_ = 0;
  std::vector<std::unique_ptr<T[], Free>> blocks_;
};

// One value per row, in RowBlocks: a per-row array that never copies
// itself to grow (a vector of a million values doubles in milliseconds,
// and several doubling at the same row count add up under the writer
// lock).
//
// Not thread-safe on its own: the owning memory's lock guards it.
template <typename T>
class ValueBlocks {
 public:
  size_t size() const { return rows_.size(); }
  // RAM held by the blocks.
  size_t bytes() const { return rows_.bytes(); }

  const T& operator[](size_t row) const { return *rows_.Row(row); }
  T& operator[](size_t row) { return *rows_.Row(row); }

  void push_back(const T& value) { rows_.Append({&value, 1}); }
  // `rows` new last values, unset (RowBlocks::Grow).
  void Grow(size_t rows) { rows_.Grow(rows); }
  // Moves the last value into `row` and drops the last.
  void RemoveRow(size_t row) { rows_.RemoveRow(row); }
  // Puts value order[i] at i (RowBlocks::Permute).
  void Permute(std::span<const uint32_t> order) { rows_.Permute(order); }
  void SwapRows(size_t a, size_t b) { rows_.SwapRows(a, b); }
  void clear() { rows_ = RowBlocks<T>(1); }

 private:
  RowBlocks<T> rows_{1};
};

}  // namespace objmem

#endif  // OBJMEM_MEMORY_ROW_BLOCKS_H_
