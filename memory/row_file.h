#ifndef OBJMEM_MEMORY_ROW_FILE_H_
#define OBJMEM_MEMORY_ROW_FILE_H_

#include <cstddef>
#include <memory>
#include <mutex>
#include <span>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace objmem {

// Rows of `width` floats in an unnamed file (O_TMPFILE, or a name unlinked
// at once): no path names it, and it is gone when the process ends, however
// it ends. Row r lies at byte r·width·4. Rows are written with pwrite and
// read through one read-only shared mapping of the whole file, so they
// live in the kernel's page cache, not in the process's anonymous memory:
// the kernel keeps them in RAM while it can, drops them under memory
// pressure (they are clean: the file has them) and reads them back from
// disk when next touched. The mapping spans kMaxBytes of address space from
// the start, so that it never moves as the file grows.
//
// The file's blocks are allocated ahead of its rows (Reserve): a write to a
// reserved row needs no new disk space, so a full disk is refused by
// Reserve, before anything is written. An I/O error of the disk ends the
// process (abort with the reason on stderr for a write; SIGBUS for a
// read): the memory cannot answer exactly without its rows, and the store
// holds them all, so a restart makes the file anew.
//
// Thread-safe: Row and Write may run on any threads at once, for rows
// below reserved(); Reserve and Shrink serialize themselves, but the
// caller must not Shrink below rows another thread is reading or writing.
class RowFile {
 public:
  // Address space mapped for the file: 1 TiB, 230 million rows of the
  // default 1,187 floats.
  static constexpr size_t kMaxBytes = size_t{1} << 40;

  // InvalidArgument when `directory` is not a folder that can hold a file,
  // or the file cannot be mapped.
  static absl::StatusOr<std::unique_ptr<RowFile>> Create(
      const std::string& directory, size_t width);
  ~RowFile();
  RowFile(const RowFile&) = delete;
  RowFile& operator=(const RowFile&) = delete;

  size_t width() const { return width_; }
  // Rows that can be written without new disk space.
  size_t reserved() const;
  // Disk space the file holds.
  size_t bytes() const { return reserved() * row_bytes_; }

  // Makes rows [0, rows) writable, allocating their blocks now:
  // ResourceExhausted naming the folder when the disk cannot hold them (or
  // they would pass kMaxBytes). A no-op when they are reserved already.
  absl::Status Reserve(size_t rows);
  // Gives back the blocks past `rows`.
  void Shrink(size_t rows);

  // `values` (width() of them) into row `row` < reserved().
  void Write(size_t row, std::span<const float> values) const;
  // Row `row` < reserved(), as last written (zeros if never).
  const float* Row(size_t row) const { return data_ + row * width_; }

 private:
  RowFile(int fd, const float* data, std::string directory, size_t width)
      : fd_(fd),
        data_(data),
        directory_(std::move(directory)),
        width_(width),
        row_bytes_(width * sizeof(float)) {}

  const int fd_;
  const float* const data_;  // kMaxBytes mapped read-only
  const std::string directory_;
  const size_t width_;
  const size_t row_bytes_;
  mutable std::mutex mutex_;  // guards reserved_ and the file's size
  size_t reserved_ = 0;
};

}  // namespace objmem

#endif  // OBJMEM_MEMORY_ROW_FILE_H_
