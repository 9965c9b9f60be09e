#include "recognition/cloud_io.h"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"

namespace objmem {
namespace {

const pcl::PCLPointField* FindField(const pcl::PCLPointCloud2& blob,
                                    std::string_view name) {
  for (const pcl::PCLPointField& field : blob.fields) {
    if (field.name == name) return &field;
  }
  return nullptr;
}

// Header lines are printable ASCII (and tabs): PCL's parsers and objmem's
// checks would otherwise split them differently.
bool IsPrintableLine(const std::string& line) {
  return std::all_of(line.begin(), line.end(), [](char c) {
    return c == '\t' || (c >= 0x20 && c < 0x7f);
  });
}

// PCL's PCD reader trusts its header and crashes on some malformed files, so
// the header is checked first: every line up to DATA is a known keyword (or a
// comment), FIELDS/SIZE/TYPE/COUNT agree, types and sizes are PCD's,
// WIDTH·HEIGHT = POINTS, and binary data is as long as the header declares.
struct PcdLayout {
  std::string mode;  // ascii, binary or binary_compressed
  std::vector<std::string> names, types;
  std::vector<uint64_t> sizes, counts;
  uint64_t width = 0, height = 1, point_bytes = 0;
  std::streamoff data_offset = 0;  // binary: where the points start
};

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

// PCL's PLY reader asserts (aborting the process) on some headers, e.g.
// colour without all of red, green and blue, so the header is checked
// first: known lines only, one vertex element first with float x, y, z,
// colour channels uchar and complete, no list in it, each property once,
// and binary data as long as the fixed-size elements declare.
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

// The points of a binary PCD whose header CheckPcdHeader accepted, as the
// blob PCL's reader would have made (0 on success, as PCL returns).
int ReadBinaryPcd(const std::string& path, const PcdLayout& layout,
                  pcl::PCLPointCloud2& blob) {
  uint32_t offset = 0;
  for (size_t i = 0; i < layout.names.size(); ++i) {
    pcl::PCLPointField field;
    field.name = layout.names[i];
    field.offset = offset;
    field.count = static_cast<uint32_t>(layout.counts[i]);
    const uint64_t size = layout.sizes[i];
    const std::string& type = layout.types[i];
    using F = pcl::PCLPointField;
    field.datatype = type == "F"   ? (size == 4 ? F::FLOAT32 : F::FLOAT64)
                     : type == "I" ? (size == 1   ? F::INT8
                                      : size == 2 ? F::INT16
                                      : size == 4 ? F::INT32
                                                  : F::INT64)
                                   : (size == 1   ? F::UINT8
                                      : size == 2 ? F::UINT16
                                      : size == 4 ? F::UINT32
                                                  : F::UINT64);
    offset += static_cast<uint32_t>(size * layout.counts[i]);
    blob.fields.push_back(field);
  }
  blob.width = static_cast<uint32_t>(layout.width);
  blob.height = static_cast<uint32_t>(layout.height);
  blob.point_step = static_cast<uint32_t>(layout.point_bytes);
  blob.row_step = blob.point_step * blob.width;
  blob.is_bigendian = false;
  blob.data.resize(layout.point_bytes * layout.width * layout.height);
  std::ifstream in(path, std::ios::binary);
  in.seekg(layout.data_offset);
  in.read(reinterpret_cast<char*>(blob.data.data()),
          static_cast<std::streamsize>(blob.data.size()));
  return in ? 0 : -1;
}

}  // namespace

absl::StatusOr<PointCloud> LoadPointCloudFile(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    return absl::NotFoundError(absl::StrCat(path, ": no such file"));
  }
  const std::string extension =
      absl::AsciiStrToLower(std::filesystem::path(path).extension().string());
  // PCL reports failures on its console as well as in its return value; the
  // returned status is the one place they are reported here.
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  pcl::PCLPointCloud2 blob;
  int rc = -1;
  try {
    if (extension == ".pcd") {
      absl::StatusOr<PcdLayout> layout = CheckPcdHeader(path);
      if (!layout.ok()) return layout.status();
      // Binary data (the dataset's format) is read here: PCL's reader
      // crashes on some well-formed headers with arbitrary point bytes
      // (found by cloud_file_fuzzer).
      rc = layout->mode == "binary" ? ReadBinaryPcd(path, *layout, blob)
                                    : pcl::io::loadPCDFile(path, blob);
    } else if (extension == ".ply") {
      if (absl::Status header = CheckPlyHeader(path); !header.ok()) {
        return header;
      }
      rc = pcl::io::loadPLYFile(path, blob);
    } else {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ": unsupported file type '", extension,
                       "'; expected .pcd or .ply"));
    }
  } catch (const std::exception& e) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": cannot be parsed: ", e.what()));
  }
  if (rc < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": cannot be parsed as ", extension.substr(1)));
  }

  const pcl::PCLPointField* axes[3] = {
      FindField(blob, "x"), FindField(blob, "y"), FindField(blob, "z")};
  for (const pcl::PCLPointField* field : axes) {
    if (field == nullptr || field->datatype != pcl::PCLPointField::FLOAT32) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ": fields x, y and z of type float are required"));
    }
  }
  const pcl::PCLPointField* color = FindField(blob, "rgb");
  if (color == nullptr) color = FindField(blob, "rgba");
  if (color != nullptr && color->datatype != pcl::PCLPointField::FLOAT32 &&
      color->datatype != pcl::PCLPointField::UINT32 &&
      color->datatype != pcl::PCLPointField::INT32) {
    return absl::InvalidArgumentError(absl::StrCat(
        path, ": field ", color->name, " must be a packed 4-byte colour"));
  }

  const size_t n = static_cast<size_t>(blob.width) * blob.height;
  if (blob.data.size() < n * blob.point_step) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": data is shorter than its header declares"));
  }
  PointCloud cloud;
  cloud.xyz.resize(3 * n);
  if (color != nullptr) cloud.rgb.resize(3 * n);
  for (size_t i = 0; i < n; ++i) {
    const uint8_t* point = blob.data.data() + i * blob.point_step;
    for (int c = 0; c < 3; ++c) {
      std::memcpy(&cloud.xyz[3 * i + c], point + axes[c]->offset,
                  sizeof(float));
    }
    if (color != nullptr) {
      uint32_t packed;
      std::memcpy(&packed, point + color->offset, sizeof(packed));
      cloud.rgb[3 * i] = static_cast<uint8_t>(packed >> 16);
      cloud.rgb[3 * i + 1] = static_cast<uint8_t>(packed >> 8);
      cloud.rgb[3 * i + 2] = static_cast<uint8_t>(packed);
    }
  }
  return cloud;
}

}  // namespace objmem
