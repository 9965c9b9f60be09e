#include "cloud_io/pcd_header.h"

#include <fstream>
#include <set>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "cloud_io/header_line.h"

namespace objmem {

absl::StatusOr<PcdLayout> CheckPcdHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  size_t fields = 0, sizes = 0, types = 0, counts = 0;
  uint64_t width = 0, height = 1, points = 0, point_bytes = 0;
  bool has_points = false, has_width = false;
  std::vector<uint64_t> size_values, count_values;
  std::vector<std::string> type_values;
  std::set<std::string> seen;  // each keyword once
  std::vector<std::string> field_names;
  const auto bad = [&](const std::string& why) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": not a valid PCD file (", why, ")"));
  };
  for (int line_number = 0; std::getline(in, line); ++line_number) {
    if (line_number > 64) return bad("no DATA line in the first 64 lines");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!IsPrintableLine(line)) {
      return bad(absl::StrCat("header line ", line_number + 1,
                              " is not printable text"));
    }
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string key;
    words >> key;
    std::vector<std::string> values;
    for (std::string v; words >> v;) values.push_back(v);
    if (!seen.insert(key).second) {
      return bad(absl::StrCat(key, " appears twice in the header"));
    }
    const auto number = [&](size_t i, uint64_t& out) {
      if (i >= values.size()) return false;
      const std::string& v = values[i];
      if (v.empty() || v.size() > 18 ||
          v.find_first_not_of("0123456789") != std::string::npos) {
        return false;
      }
      out = std::stoull(v);
      return true;
    };
    if (key == "VERSION" || key == "VIEWPOINT") {
      continue;
    } else if (key == "FIELDS") {
      fields = values.size();
      field_names = values;
    } else if (key == "SIZE" || key == "COUNT") {
      std::vector<uint64_t>& out = key == "SIZE" ? size_values : count_values;
      for (size_t i = 0; i < values.size(); ++i) {
        uint64_t v;
        if (!number(i, v) || v == 0 || v > 1 << 16) return bad(key + " value");
        out.push_back(v);
      }
      (key == "SIZE" ? sizes : counts) = values.size();
    } else if (key == "TYPE") {
      for (const std::string& type : values) {
        if (type != "F" && type != "I" && type != "U") {
          return bad("TYPE values must be F, I or U");
        }
      }
      types = values.size();
      type_values = values;
    } else if (key == "WIDTH") {
      has_width = number(0, width);
      if (!has_width) return bad("WIDTH");
    } else if (key == "HEIGHT") {
      if (!number(0, height)) return bad("HEIGHT");
    } else if (key == "POINTS") {
      has_points = number(0, points);
      if (!has_points) return bad("POINTS");
    } else if (key == "DATA") {
      if (fields == 0 || sizes != fields || types != fields ||
          (counts != 0 && counts != fields)) {
        return bad("FIELDS, SIZE, TYPE and COUNT must list the same fields");
      }
      if (!has_width || !has_points || width * height != points) {
        return bad("WIDTH x HEIGHT must equal POINTS");
      }
      for (size_t i = 0; i < fields; ++i) {
        const uint64_t size = size_values[i];
        if (type_values[i] == "F"
                ? size != 4 && size != 8
                : size != 1 && size != 2 && size != 4 && size != 8) {
          return bad("SIZE must be 4 or 8 for F, 1, 2, 4 or 8 for I and U");
        }
        point_bytes += size * (counts != 0 ? count_values[i] : 1);
      }
      const std::string mode = values.empty() ? "" : values[0];
      PcdLayout layout;
      layout.mode = mode;
      layout.names = field_names;
      layout.types = type_values;
      layout.sizes = size_values;
      layout.counts =
          counts != 0 ? count_values : std::vector<uint64_t>(fields, 1);
      layout.width = width;
      layout.height = height;
      layout.point_bytes = point_bytes;
      if (mode == "binary") {
        const std::streamoff start = in.tellg();
        layout.data_offset = start;
        in.seekg(0, std::ios::end);
        const uint64_t available = static_cast<uint64_t>(in.tellg() - start);
        if (points > available / std::max<uint64_t>(point_bytes, 1)) {
          return bad("binary data is shorter than POINTS declares");
        }
      } else if (mode == "ascii") {
        // PCL's ascii reader indexes each line's tokens without counting
        // them: every point line must hold one number per value.
        uint64_t values_per_point = 0;
        for (size_t i = 0; i < fields; ++i) {
          values_per_point += counts != 0 ? count_values[i] : 1;
        }
        std::string point_line;
        for (uint64_t point = 0; point < points; ++point) {
          if (!std::getline(in, point_line)) {
            return bad("ascii data has fewer lines than POINTS declares");
          }
          std::istringstream tokens(point_line);
          uint64_t found = 0;
          for (std::string token; tokens >> token; ++found) {
            char* end = nullptr;
            std::strtod(token.c_str(), &end);
            if (end == token.c_str() || *end != '\0') {
              return bad(absl::StrCat("ascii point ", point + 1,
                                      " has a value that is not a number"));
            }
          }
          if (found != values_per_point) {
            return bad(absl::StrCat("ascii point ", point + 1, " has ", found,
                                    " values; the fields need ",
                                    values_per_point));
          }
        }
      } else if (mode != "binary_compressed") {
        return bad("DATA must be ascii, binary or binary_compressed");
      }
      return layout;
    } else {
      return bad(absl::StrCat("unknown header line ", line_number + 1));
    }
  }
  return bad("no DATA line");
}

}  // namespace objmem
