#ifndef OBJMEM_CLOUD_FLOAT_TEXT_H_
#define OBJMEM_CLOUD_FLOAT_TEXT_H_

// Floats as people wrote them. Every float objmem prints (CLI text, JSON,
// logs, stored configurations) is the shortest decimal that reads back to
// the same float: 0.9f is "0.9", never 0.8999999761581421 (the double it
// widens to). Header only, for every room; thread-safe, never fails.

#include <charconv>
#include <cstdlib>
#include <string>
#include <vector>

namespace objmem {

// The shortest text that std::strtof reads back to `value` (std::to_chars'
// shortest round trip: "0.9", "1e-05", "1234.5"); "nan", "inf", "-inf".
inline std::string FloatText(float value) {
  char text[32];
  const std::to_chars_result end =
      std::to_chars(text, text + sizeof text, value);
  return std::string(text, end.ptr);
}

// The double nearest FloatText(value)'s decimal: a JSON writer (which prints
// the shortest text of a double) then prints FloatText(value), and a reader
// gets `value` back by narrowing. NaN and infinities pass through.
inline double JsonFloat(float value) {
  return std::strtod(FloatText(value).c_str(), nullptr);
}

// JsonFloat of each value, for a JSON array.
template <typename Floats>
std::vector<double> JsonFloats(const Floats& values) {
  std::vector<double> out;
  out.reserve(values.size());
  for (float value : values) out.push_back(JsonFloat(value));
  return out;
}

}  // namespace objmem

#endif  // OBJMEM_CLOUD_FLOAT_TEXT_H_
