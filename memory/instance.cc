#include "memory/instance.h"

#include <algorithm>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"

namespace objmem {
namespace {

// Length of the UTF-8 sequence starting at s[i], or 0 if it is invalid
// (overlong forms, surrogates and code points above U+10FFFF included).
size_t Utf8SequenceLength(std::string_view s, size_t i) {
  const auto byte = [&](size_t k) { return static_cast<uint8_t>(s[k]); };
  const uint8_t b0 = byte(i);
  if (b0 < 0x80) return 1;
  size_t length;
  uint32_t code;
  if ((b0 & 0xE0) == 0xC0) {
    length = 2, code = b0 & 0x1F;
  } else if ((b0 & 0xF0) == 0xE0) {
    length = 3, code = b0 & 0x0F;
  } else if ((b0 & 0xF8) == 0xF0) {
    length = 4, code = b0 & 0x07;
  } else {
    return 0;
  }
  if (i + length > s.size()) return 0;
  for (size_t k = 1; k < length; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
    code = (code << 6) | (byte(i + k) & 0x3F);
  }
  static constexpr uint32_t kMinimum[5] = {0, 0, 0x80, 0x800, 0x10000};
  if (code < kMinimum[length] || code > 0x10FFFF ||
      (code >= 0xD800 && code <= 0xDFFF)) {
    return 0;
  }
  return length;
}

}  // namespace

bool IsValidRobotId(std::string_view robot_id) {
  const auto allowed = [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
           (c >= '0' && c <= '9') || c == '.' || c == '_' || c == ':' ||
           c == '-';
  };
  return !robot_id.empty() && robot_id.size() <= kMaxRobotIdBytes &&
         std::all_of(robot_id.begin(), robot_id.end(), allowed);
}

absl::Status ValidateRobotId(std::string_view field,
                             std::string_view robot_id) {
  if (IsValidRobotId(robot_id)) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat(std::string(field), " is '",
                   absl::CHexEscape(std::string(robot_id.substr(0, 80))),
                   "'; it must be 1 to ", kMaxRobotIdBytes,
                   " characters of [A-Za-z0-9._:-]"));
}

absl::Status ValidateLabel(std::string_view label) {
  if (label.empty()) {
    return absl::InvalidArgumentError(
        "label is empty; it needs 1 to 128 bytes");
  }
  if (label.size() > kMaxLabelBytes) {
    return absl::InvalidArgumentError(
        absl::StrCat("label has ", label.size(), " bytes; at most ",
                     kMaxLabelBytes, " are allowed"));
  }
  for (size_t i = 0; i < label.size();) {
    const size_t length = Utf8SequenceLength(label, i);
    if (length == 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("label is not valid UTF-8 (byte ", i, ")"));
    }
    if (length == 1 &&
        (static_cast<uint8_t>(label[i]) < 0x20 || label[i] == 0x7F)) {
      return absl::InvalidArgumentError(
          absl::StrCat("label has a control character at byte ", i));
    }
    i += length;
  }
  return absl::OkStatus();
}

}  // namespace objmem
