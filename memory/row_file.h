#ifndef OBJMEM_MEMORY_ROW_FILE_H_
#define OBJMEM_MEMORY_ROW_FILE_H_

#include <atomic>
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
// read through read-only shared mappings of the file, so they live in the
// kernel's page cache, not in the process's anonymous memory: the kernel
// keeps them in RAM while it can, drops them under memory pressure (they
// are clean: the file has them) and reads them back from disk when next
// touched. The file is mapped in chunks of whole rows (about 64 MB), each
// when the rows first reach it: no mapping moves as the file grows, and
// the address space taken follows the file.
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
  // Chunks the file may be mapped in: 65,536 of about 64 MB, 4 TiB.
  static constexpr size_t kMaxChunks = 65536;

  // InvalidArgument when `directory` is not a folder that can hold a file.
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
  // the address space cannot map them). A no-op when they are reserved
  // already.
  absl::Status Reserve(size_t rows);
  // Gives back the blocks past `rows`.
  void Shrink(size_t rows);

  // `values` (width() of them) into row `row` < reserved().
  void Write(size_t row, std::span<const float> values) const;
  // Row `row` < reserved(), as last written (zeros if never).
  const float* Row(size_t row) const {
    const float* chunk =
        chunks_[row / chunk_rows_].load(std::memory_order_acquire);
    return chunk + (row % chunk_rows_) * width_;
  }

 private:
  RowFile(int fd, std::string directory, size_t width);

  const int fd_;
  const std::string directory_;
  const size_t width_;
  const size_t row_bytes_;
  // Rows per chunk: whole rows, and whole pages, so that each chunk's
  // mapping starts at a page of the file.
  const size_t chunk_rows_;
  mutable std::mutex mutex_;  // guards reserved_, the file's size, mapping
  size_t reserved_ = 0;
  // Each chunk's mapping once made, read without the mutex.
  std::unique_ptr<std::atomic<const float*>[]> chunks_;
  size_t mapped_ = 0;  // chunks made
};

}  // namespace objmem

#endif  // OBJMEM_MEMORY_ROW_FILE_H_
