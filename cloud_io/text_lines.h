#ifndef OBJMEM_CLOUD_IO_TEXT_LINES_H_
#define OBJMEM_CLOUD_IO_TEXT_LINES_H_

// The text parts of the PCD and PLY formats: header lines, the words on a
// line, and the numbers of ASCII data. Plain functions of their arguments.

#include <algorithm>
#include <charconv>
#include <cstddef>
#include <optional>
#include <string_view>
#include <system_error>
#include <vector>

#include "cloud/point_cloud.h"

namespace objmem {

// Header lines are printable ASCII (and tabs), so that a header means one
// thing to every reader of the file.
inline bool IsPrintableLine(std::string_view line) {
  return std::all_of(line.begin(), line.end(), [](char c) {
    return c == '\t' || (c >= 0x20 && c < 0x7f);
  });
}

// The lines of a file's bytes, one after another, without their "\n" or
// "\r\n"; position() is where the next line starts (after the header: where
// the data does).
class LineCursor {
 public:
  explicit LineCursor(std::string_view bytes) : bytes_(bytes) {}

  // The next line, or nullopt when the bytes are used up.
  std::optional<std::string_view> Next() {
    if (position_ >= bytes_.size()) return std::nullopt;
    const size_t end = std::min(bytes_.find('\n', position_), bytes_.size());
    std::string_view line = bytes_.substr(position_, end - position_);
    position_ = end + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return line;
  }

  size_t position() const { return std::min(position_, bytes_.size()); }

 private:
  std::string_view bytes_;
  size_t position_ = 0;
};

// The words of a line, split at blanks.
inline std::vector<std::string_view> Words(std::string_view line) {
  constexpr std::string_view kBlanks = " \t\v\f\r";
  std::vector<std::string_view> words;
  for (size_t start = line.find_first_not_of(kBlanks);
       start != std::string_view::npos;) {
    const size_t end =
        std::min(line.find_first_of(kBlanks, start), line.size());
    words.push_back(line.substr(start, end - start));
    start = line.find_first_not_of(kBlanks, end);
  }
  return words;
}

// A number as ASCII data writes it: decimal or exponent notation, "nan" or
// "inf" in any case, with an optional sign; nullopt for anything else.
template <typename T>
std::optional<T> ParseNumber(std::string_view word) {
  if (!word.empty() && word.front() == '+') word.remove_prefix(1);
  T value{};
  const auto [end, error] =
      std::from_chars(word.data(), word.data() + word.size(), value);
  if (error != std::errc() || end != word.data() + word.size() ||
      word.empty()) {
    return std::nullopt;
  }
  return value;
}

// The next line of ASCII data that holds anything (blank lines are passed
// over), or nullopt at the end.
inline std::optional<std::string_view> NextDataLine(LineCursor& lines) {
  std::optional<std::string_view> line = lines.Next();
  while (line && Words(*line).empty()) line = lines.Next();
  return line;
}

// A coordinate written as text, as the float a cloud keeps: parsed as a
// float directly (correctly rounded, no double rounding), and beyond
// float's range through the double (infinite, so that PrepareCloud drops
// the point, as any received coordinate); nullopt when it is no number.
inline std::optional<float> ParseCoordinate(std::string_view word) {
  if (const std::optional<float> single = ParseNumber<float>(word)) {
    return single;
  }
  const std::optional<double> value = ParseNumber<double>(word);
  if (!value) return std::nullopt;
  return CoordinateFromDouble(*value);
}

}  // namespace objmem

#endif  // OBJMEM_CLOUD_IO_TEXT_LINES_H_
