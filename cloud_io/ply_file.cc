#include "cloud_io/ply_file.h"

#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "cloud_io/point_cloud2.h"
#include "cloud_io/text_lines.h"

namespace objmem {
namespace {

struct PlyProperty {
  std::string name;
  std::string type;     // "list" for a list
  uint64_t offset = 0;  // bytes into a binary row
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  uint64_t row_bytes = 0;
  bool has_list = false;
  std::vector<PlyProperty> properties;

  const PlyProperty* Find(std::string_view property) const {
    for (const PlyProperty& p : properties) {
      if (p.name == property) return &p;
    }
    return nullptr;
  }
};

struct PlyLayout {
  std::string format;  // ascii, binary_little_endian or binary_big_endian
  PlyElement vertex;
  size_t data_offset = 0;
};

const std::map<std::string, int, std::less<>>& TypeBytes() {
  static const auto* types = new std::map<std::string, int, std::less<>>{
      {"char", 1},  {"uchar", 1},   {"int8", 1},   {"uint8", 1},
      {"short", 2}, {"ushort", 2},  {"int16", 2},  {"uint16", 2},
      {"int", 4},   {"uint", 4},    {"int32", 4},  {"uint32", 4},
      {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
  return *types;
}

bool IsReal(std::string_view type) {
  return type == "float" || type == "float32" || type == "double" ||
         type == "float64";
}

absl::Status Bad(std::string_view name, std::string_view why) {
  return absl::InvalidArgumentError(absl::StrCat(
      std::string(name), ": not a valid PLY file (", std::string(why), ")"));
}

absl::StatusOr<PlyLayout> ParseHeader(std::string_view bytes,
                                      std::string_view name) {
  const auto bad = [&](std::string_view why) { return Bad(name, why); };
  LineCursor lines(bytes);
  std::vector<PlyElement> elements;
  std::string format;
  for (int line_number = 0;; ++line_number) {
    const std::optional<std::string_view> line = lines.Next();
    if (!line) return bad("no end_header");
    if (line_number > 256) return bad("no end_header in the first 256 lines");
    if (!IsPrintableLine(*line)) {
      return bad(absl::StrCat("header line ", line_number + 1,
                              " is not printable text"));
    }
    const std::vector<std::string_view> w = Words(*line);
    if (line_number == 0) {
      if (w.size() != 1 || w[0] != "ply") return bad("first line is not ply");
      continue;
    }
    if (w.empty()) {
      return bad(absl::StrCat("empty header line ", line_number + 1));
    }
    if (w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "format") {
      if (w.size() != 3 || (w[1] != "ascii" && w[1] != "binary_little_endian" &&
                            w[1] != "binary_big_endian")) {
        return bad(
            "format must be ascii, binary_little_endian or "
            "binary_big_endian");
      }
      format = std::string(w[1]);
    } else if (w[0] == "element") {
      if (w.size() != 3 || w[2].empty() || w[2].size() > 12 ||
          w[2].find_first_not_of("0123456789") != std::string_view::npos) {
        return bad(absl::StrCat("element line ", line_number + 1));
      }
      PlyElement element;
      element.name = std::string(w[1]);
      element.count = *ParseNumber<uint64_t>(w[2]);
      elements.push_back(std::move(element));
    } else if (w[0] == "property") {
      if (elements.empty()) return bad("property before any element");
      PlyElement& element = elements.back();
      const bool list = w.size() == 5 && w[1] == "list";
      PlyProperty property;
      property.name = std::string(w.back());
      if (list) {
        if (!TypeBytes().contains(w[2]) || !TypeBytes().contains(w[3])) {
          return bad(
              absl::StrCat("property list types, line ", line_number + 1));
        }
        element.has_list = true;
        property.type = "list";
      } else if (w.size() != 3 || !TypeBytes().contains(w[1])) {
        return bad(absl::StrCat("property line ", line_number + 1));
      } else {
        property.type = std::string(w[1]);
        property.offset = element.row_bytes;
        element.row_bytes += TypeBytes().find(w[1])->second;
      }
      if (element.Find(property.name) != nullptr) {
        return bad("property " + property.name + " appears twice");
      }
      element.properties.push_back(std::move(property));
    } else if (w[0] == "end_header") {
      if (format.empty()) return bad("no format line");
      if (elements.empty() || elements[0].name != "vertex") {
        return bad("the first element must be vertex");
      }
      const PlyElement& vertex = elements[0];
      if (vertex.has_list) return bad("the vertex element has a list");
      for (const char* axis : {"x", "y", "z"}) {
        const PlyProperty* p = vertex.Find(axis);
        if (p == nullptr || !IsReal(p->type)) {
          return bad(absl::StrCat("vertex needs a float property ", axis));
        }
      }
      int channels = 0;
      for (const char* channel : {"red", "green", "blue", "alpha"}) {
        const PlyProperty* p = vertex.Find(channel);
        if (p == nullptr) continue;
        if (p->type != "uchar" && p->type != "uint8") {
          return bad(
              absl::StrCat("colour property ", channel, " must be uchar"));
        }
        ++channels;
      }
      const bool rgb = vertex.Find("red") != nullptr &&
                       vertex.Find("green") != nullptr &&
                       vertex.Find("blue") != nullptr;
      if (channels > 0 && !rgb) {
        return bad("colour needs all of red, green and blue");
      }
      if (vertex.count >= uint64_t{1} << 32) {
        return bad("a vertex element of 2^32 or more");
      }
      PlyLayout layout{format, vertex, lines.position()};
      if (format != "ascii") {
        uint64_t needed = 0;
        for (const PlyElement& element : elements) {
          if (element.has_list) break;  // variable-length from here on
          if (element.row_bytes != 0 &&
              element.count > (uint64_t{1} << 40) / element.row_bytes) {
            return bad("element counts are too large");
          }
          needed += element.count * element.row_bytes;
        }
        if (bytes.size() - layout.data_offset < needed) {
          return bad("binary data is shorter than the elements declare");
        }
      }
      return layout;
    } else {
      return bad(absl::StrCat("unknown header line ", line_number + 1));
    }
  }
}

absl::StatusOr<PointCloud> DecodeBinary(const PlyLayout& layout,
                                        std::string_view data,
                                        std::string_view name) {
  const PlyElement& vertex = layout.vertex;
  const PlyProperty* axes[3] = {vertex.Find("x"), vertex.Find("y"),
                                vertex.Find("z")};
  const uint64_t size = TypeBytes().find(axes[0]->type)->second;
  for (const PlyProperty* axis : axes) {
    if (static_cast<uint64_t>(TypeBytes().find(axis->type)->second) != size) {
      return Bad(name, "vertex x, y and z must have one type");
    }
  }
  if (vertex.row_bytes * vertex.count >= uint64_t{1} << 32) {
    return Bad(name, "vertex data of 4 GiB or more");
  }
  PointCloud2Layout points;
  points.width = static_cast<uint32_t>(vertex.count);
  points.point_step = static_cast<uint32_t>(vertex.row_bytes);
  points.row_step = points.point_step * points.width;
  points.is_bigendian = layout.format == "binary_big_endian";
  const uint32_t coordinate =
      size == 8 ? PointField::kFloat64 : PointField::kFloat32;
  for (const PlyProperty* axis : axes) {
    points.fields.push_back(
        {axis->name, static_cast<uint32_t>(axis->offset), coordinate, 1});
  }
  if (vertex.Find("red") != nullptr) {
    // PointCloud2's names for the channels.
    const std::pair<const char*, const char*> channels[3] = {
        {"red", "r"}, {"green", "g"}, {"blue", "b"}};
    for (const auto& [ply, ros] : channels) {
      points.fields.push_back({ros,
                               static_cast<uint32_t>(vertex.Find(ply)->offset),
                               PointField::kUint8, 1});
    }
  }
  return DecodePointCloud2(points, data, std::numeric_limits<uint64_t>::max());
}

absl::StatusOr<PointCloud> DecodeAscii(const PlyLayout& layout,
                                       std::string_view data,
                                       std::string_view name) {
  const PlyElement& vertex = layout.vertex;
  const auto word_of = [&](std::string_view property) -> int64_t {
    for (size_t i = 0; i < vertex.properties.size(); ++i) {
      if (vertex.properties[i].name == property) return static_cast<int64_t>(i);
    }
    return -1;
  };
  const int64_t axes[3] = {word_of("x"), word_of("y"), word_of("z")};
  const int64_t channels[3] = {word_of("red"), word_of("green"),
                               word_of("blue")};
  const bool color = channels[0] >= 0;
  // A value takes at least one character and one blank: a longer claim is
  // refused before anything is allocated for it.
  if (vertex.count > data.size() / (2 * vertex.properties.size()) + 1) {
    return Bad(name, "ascii data has fewer lines than the vertices declared");
  }
  PointCloud cloud;
  cloud.xyz.resize(3 * vertex.count);
  if (color) cloud.rgb.resize(3 * vertex.count);
  LineCursor lines(data);
  for (uint64_t point = 0; point < vertex.count; ++point) {
    const std::optional<std::string_view> line = NextDataLine(lines);
    if (!line) {
      return Bad(name, "ascii data has fewer lines than the vertices declared");
    }
    const std::vector<std::string_view> words = Words(*line);
    if (words.size() != vertex.properties.size()) {
      return Bad(name,
                 absl::StrCat("ascii vertex ", point + 1, " has ", words.size(),
                              " values; the properties "
                              "need ",
                              vertex.properties.size()));
    }
    for (int axis = 0; axis < 3; ++axis) {
      const std::optional<float> value = ParseCoordinate(words[axes[axis]]);
      if (!value) {
        return Bad(name, absl::StrCat("ascii vertex ", point + 1,
                                      " has a coordinate that is not a "
                                      "number"));
      }
      cloud.xyz[3 * point + axis] = *value;
    }
    if (!color) continue;
    for (int c = 0; c < 3; ++c) {
      const std::optional<uint32_t> channel =
          ParseNumber<uint32_t>(words[channels[c]]);
      if (!channel || *channel > 255) {
        return Bad(name, absl::StrCat("ascii vertex ", point + 1,
                                      " has a colour channel outside 0..255"));
      }
      cloud.rgb[3 * point + c] = static_cast<uint8_t>(*channel);
    }
  }
  return cloud;
}

}  // namespace

absl::StatusOr<SceneCloud> ReadPly(std::string_view bytes,
                                   std::string_view name) {
  absl::StatusOr<PlyLayout> layout = ParseHeader(bytes, name);
  if (!layout.ok()) return layout.status();
  const std::string_view data = bytes.substr(layout->data_offset);
  absl::StatusOr<PointCloud> points = layout->format == "ascii"
                                          ? DecodeAscii(*layout, data, name)
                                          : DecodeBinary(*layout, data, name);
  if (!points.ok()) return points.status();
  SceneCloud scene;
  scene.points = *std::move(points);
  scene.width = static_cast<uint32_t>(layout->vertex.count);
  scene.height = 1;
  return scene;
}

}  // namespace objmem
