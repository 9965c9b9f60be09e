#include "memory/descriptor_rows.h"

#include <algorithm>
#include <vector>

namespace objmem {
namespace {

// Rows reserved beyond those asked for: an eighth more, 1,024 at least,
// so that the file grows (and its disk is asked) a few times per doubling
// rather than at every write.
size_t WithHeadroom(size_t rows) {
  return rows + std::max<size_t>(1024, rows / 8);
}

}  // namespace

absl::StatusOr<std::unique_ptr<DescriptorRows>> DescriptorRows::Create(
    const Layout& layout, const std::string& file_directory) {
  const size_t width = (layout.shape_bounded ? layout.shape : 0) +
                       (layout.color_bounded ? layout.color : 0);
  std::unique_ptr<RowFile> file;
  if (!file_directory.empty() && width > 0) {
    absl::StatusOr<std::unique_ptr<RowFile>> made =
        RowFile::Create(file_directory, width);
    if (!made.ok()) return made.status();
    file = *std::move(made);
  }
  return std::unique_ptr<DescriptorRows>(
      new DescriptorRows(layout, std::move(file)));
}

DescriptorRows::DescriptorRows(const Layout& layout,
                               std::unique_ptr<RowFile> file)
    : layout_(layout),
      shape_in_file_(file && layout.shape_bounded),
      color_in_file_(file && layout.color_bounded),
      shapes_(shape_in_file_ ? 0 : layout.shape),
      colors_(color_in_file_ ? 0 : layout.color),
      file_(std::move(file)) {}

absl::Status DescriptorRows::Reserve(size_t rows) {
  if (!file_ || rows <= file_->reserved()) return absl::OkStatus();
  if (file_->Reserve(WithHeadroom(rows)).ok()) return absl::OkStatus();
  return file_->Reserve(rows);  // the headroom may be what does not fit
}

void DescriptorRows::Grow(size_t rows) {
  if (!shape_in_file_) shapes_.Grow(rows);
  if (!color_in_file_) colors_.Grow(rows);
  size_ += rows;
}

void DescriptorRows::Fill(size_t row, std::span<const float> shape,
                          std::span<const float> color) {
  if (!shape_in_file_) shapes_.Fill(row, shape);
  if (!color_in_file_) colors_.Fill(row, color);
  if (!file_) return;
  thread_local std::vector<float> values;
  values.clear();
  if (shape_in_file_) values.insert(values.end(), shape.begin(), shape.end());
  if (color_in_file_) values.insert(values.end(), color.begin(), color.end());
  file_->Write(row, values);
}

void DescriptorRows::RemoveRow(size_t row) {
  const size_t last = size_ - 1;
  if (!shape_in_file_) shapes_.RemoveRow(row);
  if (!color_in_file_) colors_.RemoveRow(row);
  if (file_ && row != last) {
    file_->Write(row, {file_->Row(last), file_->width()});
  }
  --size_;
  // Blocks are given back once the rows need less than half the file.
  if (file_ && 2 * WithHeadroom(size_) < file_->reserved()) {
    file_->Shrink(WithHeadroom(size_));
  }
}

RowValues DescriptorRows::Row(size_t row) const {
  if (!file_) return RowValues{shapes_.View(row), colors_.View(row)};
  const float* filed = file_->Row(row);
  RowValues out;
  if (shape_in_file_) {
    out.shape = {filed, layout_.shape};
    filed += layout_.shape;
  } else {
    out.shape = shapes_.View(row);
  }
  out.color = color_in_file_ ? std::span<const float>(filed, layout_.color)
                             : colors_.View(row);
  return out;
}

std::span<const float> DescriptorRows::ShapeInRam(size_t row) const {
  return shapes_.View(row);
}

std::span<const float> DescriptorRows::ColorInRam(size_t row) const {
  return colors_.View(row);
}

}  // namespace objmem
