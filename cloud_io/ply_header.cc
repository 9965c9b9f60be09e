#include "cloud_io/ply_header.h"

#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "cloud_io/header_line.h"

namespace objmem {

absl::Status CheckPlyHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const auto bad = [&](const std::string& why) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": not a valid PLY file (", why, ")"));
  };
  static const std::map<std::string, int> kTypeBytes = {
      {"char", 1},  {"uchar", 1},   {"int8", 1},   {"uint8", 1},
      {"short", 2}, {"ushort", 2},  {"int16", 2},  {"uint16", 2},
      {"int", 4},   {"uint", 4},    {"int32", 4},  {"uint32", 4},
      {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
  struct Element {
    std::string name;
    uint64_t count = 0;
    uint64_t row_bytes = 0;
    bool has_list = false;
    std::map<std::string, std::string> properties;  // name -> type
  };
  std::vector<Element> elements;
  std::string line, format;
  for (int line_number = 0; std::getline(in, line); ++line_number) {
    if (line_number > 256) return bad("no end_header in the first 256 lines");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!IsPrintableLine(line)) {
      return bad(absl::StrCat("header line ", line_number + 1,
                              " is not printable text"));
    }
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string word; words >> word;) w.push_back(word);
    if (line_number == 0) {
      if (w.size() != 1 || w[0] != "ply") return bad("first line is not ply");
      continue;
    }
    if (w.empty())
      return bad(absl::StrCat("empty header line ", line_number + 1));
    if (w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "format") {
      if (w.size() != 3 || (w[1] != "ascii" && w[1] != "binary_little_endian" &&
                            w[1] != "binary_big_endian")) {
        return bad(
            "format must be ascii, binary_little_endian or "
            "binary_big_endian");
      }
      format = w[1];
    } else if (w[0] == "element") {
      if (w.size() != 3 || w[2].empty() || w[2].size() > 12 ||
          w[2].find_first_not_of("0123456789") != std::string::npos) {
        return bad(absl::StrCat("element line ", line_number + 1));
      }
      Element element;
      element.name = w[1];
      element.count = std::stoull(w[2]);
      elements.push_back(std::move(element));
    } else if (w[0] == "property") {
      if (elements.empty()) return bad("property before any element");
      Element& element = elements.back();
      const bool list = w.size() == 5 && w[1] == "list";
      if (list) {
        if (!kTypeBytes.contains(w[2]) || !kTypeBytes.contains(w[3])) {
          return bad(
              absl::StrCat("property list types, line ", line_number + 1));
        }
        element.has_list = true;
      } else if (w.size() != 3 || !kTypeBytes.contains(w[1])) {
        return bad(absl::StrCat("property line ", line_number + 1));
      } else {
        element.row_bytes += kTypeBytes.at(w[1]);
      }
      if (!element.properties.emplace(w.back(), list ? "list" : w[1]).second) {
        return bad("property " + w.back() + " appears twice");
      }
    } else if (w[0] == "end_header") {
      if (format.empty()) return bad("no format line");
      if (elements.empty() || elements[0].name != "vertex") {
        return bad("the first element must be vertex");
      }
      const Element& vertex = elements[0];
      if (vertex.has_list) return bad("the vertex element has a list");
      for (const char* axis : {"x", "y", "z"}) {
        auto it = vertex.properties.find(axis);
        if (it == vertex.properties.end() ||
            (it->second != "float" && it->second != "float32" &&
             it->second != "double" && it->second != "float64")) {
          return bad(absl::StrCat("vertex needs a float property ", axis));
        }
      }
      int channels = 0;
      for (const char* channel : {"red", "green", "blue", "alpha"}) {
        auto it = vertex.properties.find(channel);
        if (it == vertex.properties.end()) continue;
        if (it->second != "uchar" && it->second != "uint8") {
          return bad(
              absl::StrCat("colour property ", channel, " must be uchar"));
        }
        ++channels;
      }
      const bool rgb = vertex.properties.contains("red") &&
                       vertex.properties.contains("green") &&
                       vertex.properties.contains("blue");
      if (channels > 0 && !rgb) {
        return bad("colour needs all of red, green and blue");
      }
      if (format != "ascii") {
        uint64_t needed = 0;
        for (const Element& element : elements) {
          if (element.has_list) break;  // variable-length from here on
          if (element.row_bytes != 0 &&
              element.count > (uint64_t{1} << 40) / element.row_bytes) {
            return bad("element counts are too large");
          }
          needed += element.count * element.row_bytes;
        }
        const std::streamoff start = in.tellg();
        in.seekg(0, std::ios::end);
        if (static_cast<uint64_t>(in.tellg() - start) < needed) {
          return bad("binary data is shorter than the elements declare");
        }
      }
      return absl::OkStatus();
    } else {
      return bad(absl::StrCat("unknown header line ", line_number + 1));
    }
  }
  return bad("no end_header");
}

}  // namespace objmem
