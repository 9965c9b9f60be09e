#include "memory/row_file.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numeric>
#include <string>

#include "absl/strings/str_cat.h"

namespace objmem {
namespace {

// The I/O error contract of the header: the process ends, saying why.
[[noreturn]] void Fail(const char* what, const std::string& directory,
                       int error) {
  std::fprintf(stderr, "objmem: the memory's row file in %s: %s: %s\n",
               directory.c_str(), what, std::strerror(error));
  std::abort();
}

// All of [offset, offset + bytes) by pwrite, which may write less; errno
// or 0.
int WriteWhole(int fd, const char* data, size_t bytes, off_t offset) {
  while (bytes > 0) {
    const ssize_t moved = ::pwrite(fd, data, bytes, offset);
    if (moved < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (moved == 0) return EIO;
    data += moved;
    bytes -= static_cast<size_t>(moved);
    offset += moved;
  }
  return 0;
}

}  // namespace

absl::StatusOr<std::unique_ptr<RowFile>> RowFile::Create(
    const std::string& directory, size_t width) {
  int fd = ::open(directory.c_str(), O_TMPFILE | O_RDWR | O_CLOEXEC, 0600);
  if (fd < 0 && (errno == EOPNOTSUPP || errno == EISDIR)) {
    // A file system without O_TMPFILE: a name, unlinked at once.
    std::string name = directory + "/objmem-rows-XXXXXX";
    fd = ::mkostemp(name.data(), O_CLOEXEC);
    if (fd >= 0) ::unlink(name.c_str());
  }
  if (fd < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("cannot make the memory's row file in ", directory, ": ",
                     std::strerror(errno)));
  }
  return std::unique_ptr<RowFile>(new RowFile(fd, directory, width));
}

RowFile::RowFile(int fd, std::string directory, size_t width)
    : fd_(fd),
      directory_(std::move(directory)),
      width_(width),
      row_bytes_(width * sizeof(float)),
      // 4096 / gcd rows fill whole pages; as many of them as fit 64 MB.
      chunk_rows_([this] {
        const size_t page_rows = 4096 / std::gcd(row_bytes_, size_t{4096});
        return page_rows * std::max<size_t>(1, (size_t{64} << 20) /
                                                   (page_rows * row_bytes_));
      }()),
      chunks_(new std::atomic<const float*>[kMaxChunks]) {}

RowFile::~RowFile() {
  for (size_t c = 0; c < mapped_; ++c) {
    ::munmap(const_cast<float*>(chunks_[c].load()), chunk_rows_ * row_bytes_);
  }
  ::close(fd_);
}

size_t RowFile::reserved() const {
  std::lock_guard lock(mutex_);
  return reserved_;
}

absl::Status RowFile::Reserve(size_t rows) {
  std::lock_guard lock(mutex_);
  if (rows <= reserved_) return absl::OkStatus();
  const size_t chunks = (rows + chunk_rows_ - 1) / chunk_rows_;
  if (chunks > kMaxChunks) {
    return absl::ResourceExhaustedError(
        absl::StrCat("the memory's row file in ", directory_, " cannot hold ",
                     rows, " rows: at most ", kMaxChunks * chunk_rows_));
  }
  // A chunk's mapping reaches past the file's end; its pages there are
  // never touched (only rows below reserved() are read).
  const size_t chunk_bytes = chunk_rows_ * row_bytes_;
  for (; mapped_ < chunks; ++mapped_) {
    void* chunk = ::mmap(nullptr, chunk_bytes, PROT_READ, MAP_SHARED, fd_,
                         static_cast<off_t>(mapped_ * chunk_bytes));
    if (chunk == MAP_FAILED) {
      return absl::ResourceExhaustedError(
          absl::StrCat("the memory's row file in ", directory_,
                       " cannot be mapped: ", std::strerror(errno)));
    }
    chunks_[mapped_].store(static_cast<const float*>(chunk),
                           std::memory_order_release);
  }
  const off_t from = static_cast<off_t>(reserved_ * row_bytes_);
  const off_t length = static_cast<off_t>((rows - reserved_) * row_bytes_);
  if (const int error = ::posix_fallocate(fd_, from, length); error != 0) {
    // Whatever part was allocated past the reserved rows is given back.
    (void)::ftruncate(fd_, from);
    return absl::ResourceExhaustedError(absl::StrCat(
        "the memory's row file in ", directory_, " cannot grow to ", rows,
        " rows (", rows * row_bytes_, " bytes): ", std::strerror(error)));
  }
  reserved_ = rows;
  return absl::OkStatus();
}

void RowFile::Shrink(size_t rows) {
  std::lock_guard lock(mutex_);
  if (rows >= reserved_) return;
  if (::ftruncate(fd_, static_cast<off_t>(rows * row_bytes_)) != 0) {
    Fail("cannot give back its blocks", directory_, errno);
  }
  reserved_ = rows;
}

void RowFile::Write(size_t row, std::span<const float> values) const {
  const auto* data = reinterpret_cast<const char*>(values.data());
  if (const int error = WriteWhole(fd_, data, row_bytes_,
                                   static_cast<off_t>(row * row_bytes_));
      error != 0) {
    Fail("cannot write a row", directory_, error);
  }
}

}  // namespace objmem
