#ifndef OBJMEM_MEMORY_DESCRIPTOR_ROWS_H_
#define OBJMEM_MEMORY_DESCRIPTOR_ROWS_H_

#include <cstddef>
#include <memory>
#include <span>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "memory/ball_index.h"
#include "memory/row_blocks.h"
#include "memory/row_file.h"

namespace objmem {

// A memory's exact descriptors by row: each row's shape and colour floats.
// A term that the search bounds with a byte index (QuantizedL1Index) is read
// exactly only for the few rows that can win, and to keep the balls: given
// a folder, such terms are kept in a RowFile there (the shape's, then the
// colour's, side by side), in the page cache rather than the process's own
// memory, which then holds their byte codes alone (1.3 KB an instance
// instead of 6 KB, by default). Every other term is read for each row a
// search bounds, and stays in RAM (RowBlocks).
//
// Not thread-safe on its own: the owning memory's lock guards it, except
// that Reserve may run beside anything, and Fill for distinct rows on
// several threads at once (as RowBlocks::Fill).
class DescriptorRows {
 public:
  struct Layout {
    size_t shape = 0;  // values of each term
    size_t color = 0;
    // Whether the term is read only for re-ranking and upkeep, so that
    // it may leave RAM.
    bool shape_bounded = false;
    bool color_bounded = false;
  };
  // An empty `file_directory` keeps every term in RAM. InvalidArgument when
  // the folder cannot hold the file (RowFile::Create).
  static absl::StatusOr<std::unique_ptr<DescriptorRows>> Create(
      const Layout& layout, const std::string& file_directory);

  size_t size() const { return size_; }

  // Makes room for `rows` rows in all, so that growing to them cannot fail:
  // ResourceExhausted naming the folder when the file's disk cannot hold
  // them. Thread-safe.
  absl::Status Reserve(size_t rows);
  // `rows` new last rows, unset until Fill sets them; Reserve must have
  // made room for them.
  void Grow(size_t rows);
  void Fill(size_t row, std::span<const float> shape,
            std::span<const float> color);
  // Moves the last row into `row` and drops the last.
  void RemoveRow(size_t row);

  // Row `row`'s values (those in the file through its mapping).
  RowValues Row(size_t row) const;
  // A term kept in RAM (one not bounded), for the search's exact measures
  // of every member it bounds; not for a term in the file.
  std::span<const float> ShapeInRam(size_t row) const;
  std::span<const float> ColorInRam(size_t row) const;

  // RAM held by the rows, and disk space held by their file.
  size_t ram_bytes() const { return shapes_.bytes() + colors_.bytes(); }
  size_t file_bytes() const { return file_ ? file_->bytes() : 0; }

 private:
  DescriptorRows(const Layout& layout, std::unique_ptr<RowFile> file);

  const Layout layout_;
  const bool shape_in_file_;
  const bool color_in_file_;
  // In RAM: the terms not in the file (width 0 for a term that is).
  RowBlocks<float> shapes_;
  RowBlocks<float> colors_;
  std::unique_ptr<RowFile> file_;  // null when every term is in RAM
  size_t size_ = 0;
};

}  // namespace objmem

#endif  // OBJMEM_MEMORY_DESCRIPTOR_ROWS_H_
