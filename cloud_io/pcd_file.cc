#include "cloud_io/pcd_file.h"

#include <bit>
#include <cstdint>
#include <cstring>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "cloud_io/lzf.h"
#include "cloud_io/point_cloud2.h"
#include "cloud_io/text_lines.h"

namespace objmem {
namespace {

struct PcdField {
  std::string name;
  char type = 'F';  // F, I or U
  uint64_t size = 4, count = 1;
  uint64_t offset = 0;  // bytes into a point
  uint64_t word = 0;    // values into an ascii line
};

struct PcdLayout {
  std::string mode;  // ascii, binary or binary_compressed
  std::vector<PcdField> fields;
  uint64_t width = 0, height = 1, points = 0, point_bytes = 0;
  uint64_t values_per_point = 0;  // words on an ascii line
  size_t data_offset = 0;         // where the data starts
};

// What is read of each point: x, y, z and, when present, the packed colour.
struct Selected {
  const PcdField* axes[3] = {};
  const PcdField* color = nullptr;
};

absl::Status Bad(std::string_view name, std::string_view why) {
  return absl::InvalidArgumentError(absl::StrCat(
      std::string(name), ": not a valid PCD file (", std::string(why), ")"));
}

absl::StatusOr<PcdLayout> ParseHeader(std::string_view bytes,
                                      std::string_view name) {
  LineCursor lines(bytes);
  std::vector<std::string_view> names, types;
  std::vector<uint64_t> sizes, counts;
  uint64_t width = 0, height = 1, points = 0;
  bool has_points = false, has_width = false;
  std::set<std::string, std::less<>> seen;  // each keyword once
  const auto bad = [&](std::string_view why) { return Bad(name, why); };
  for (int line_number = 0;; ++line_number) {
    const std::optional<std::string_view> line = lines.Next();
    if (!line) return bad("no DATA line");
    if (line_number > 64) return bad("no DATA line in the first 64 lines");
    if (!IsPrintableLine(*line)) {
      return bad(absl::StrCat("header line ", line_number + 1,
                              " is not printable text"));
    }
    if (line->empty() || line->front() == '#') continue;
    std::vector<std::string_view> values = Words(*line);
    if (values.empty()) continue;
    const std::string_view key = values.front();
    values.erase(values.begin());
    if (!seen.emplace(key).second) {
      return bad(
          absl::StrCat(std::string(key), " appears twice in the header"));
    }
    const auto number = [&](size_t i) -> std::optional<uint64_t> {
      if (i >= values.size()) return std::nullopt;
      const std::string_view v = values[i];
      if (v.empty() || v.size() > 18 ||
          v.find_first_not_of("0123456789") != std::string_view::npos) {
        return std::nullopt;
      }
      return ParseNumber<uint64_t>(v);
    };
    if (key == "VERSION" || key == "VIEWPOINT") {
      continue;
    } else if (key == "FIELDS") {
      names = values;
    } else if (key == "SIZE" || key == "COUNT") {
      std::vector<uint64_t>& out = key == "SIZE" ? sizes : counts;
      for (size_t i = 0; i < values.size(); ++i) {
        const std::optional<uint64_t> v = number(i);
        if (!v || *v == 0 || *v > 1 << 16) {
          return bad(absl::StrCat(std::string(key), " value"));
        }
        out.push_back(*v);
      }
    } else if (key == "TYPE") {
      for (std::string_view type : values) {
        if (type != "F" && type != "I" && type != "U") {
          return bad("TYPE values must be F, I or U");
        }
      }
      types = values;
    } else if (key == "WIDTH") {
      const std::optional<uint64_t> v = number(0);
      if (!v) return bad("WIDTH");
      width = *v;
      has_width = true;
    } else if (key == "HEIGHT") {
      const std::optional<uint64_t> v = number(0);
      if (!v) return bad("HEIGHT");
      height = *v;
    } else if (key == "POINTS") {
      const std::optional<uint64_t> v = number(0);
      if (!v) return bad("POINTS");
      points = *v;
      has_points = true;
    } else if (key == "DATA") {
      if (names.empty() || sizes.size() != names.size() ||
          types.size() != names.size() ||
          (!counts.empty() && counts.size() != names.size())) {
        return bad("FIELDS, SIZE, TYPE and COUNT must list the same fields");
      }
      // Each below 2^32 (the formats' own width and height), so that the
      // products below cannot overflow.
      if (!has_width || !has_points || width >= uint64_t{1} << 32 ||
          height >= uint64_t{1} << 32 || width * height != points) {
        return bad("WIDTH x HEIGHT must equal POINTS");
      }
      PcdLayout layout;
      layout.mode = values.empty() ? "" : std::string(values[0]);
      layout.width = width;
      layout.height = height;
      layout.points = points;
      for (size_t i = 0; i < names.size(); ++i) {
        PcdField field;
        field.name = std::string(names[i]);
        field.type = types[i][0];
        field.size = sizes[i];
        field.count = counts.empty() ? 1 : counts[i];
        if (field.type == 'F' ? field.size != 4 && field.size != 8
                              : field.size != 1 && field.size != 2 &&
                                    field.size != 4 && field.size != 8) {
          return bad("SIZE must be 4 or 8 for F, 1, 2, 4 or 8 for I and U");
        }
        field.offset = layout.point_bytes;
        field.word = layout.values_per_point;
        layout.point_bytes += field.size * field.count;
        layout.values_per_point += field.count;
        layout.fields.push_back(std::move(field));
      }
      // Bounds that keep every product below in 64 bits, and a row in the
      // 32 bits of PointCloud2's row_step.
      if (layout.point_bytes >= uint64_t{1} << 32 ||
          layout.point_bytes * width >= uint64_t{1} << 32) {
        return bad("a row of points takes 4 GiB or more");
      }
      layout.data_offset = lines.position();
      if (layout.mode != "ascii" && layout.mode != "binary" &&
          layout.mode != "binary_compressed") {
        return bad("DATA must be ascii, binary or binary_compressed");
      }
      return layout;
    } else {
      return bad(absl::StrCat("unknown header line ", line_number + 1));
    }
  }
}

const PcdField* Find(const PcdLayout& layout, std::string_view field_name) {
  for (const PcdField& field : layout.fields) {
    if (field.name == field_name) return &field;
  }
  return nullptr;
}

absl::StatusOr<Selected> Select(const PcdLayout& layout,
                                std::string_view name) {
  Selected selected{{Find(layout, "x"), Find(layout, "y"), Find(layout, "z")},
                    Find(layout, "rgb")};
  for (const PcdField* axis : selected.axes) {
    if (axis == nullptr || axis->type != 'F' ||
        axis->size != selected.axes[0]->size) {
      return absl::InvalidArgumentError(absl::StrCat(
          std::string(name),
          ": fields x, y and z of type float are required (F, of one size)"));
    }
  }
  if (selected.color == nullptr) selected.color = Find(layout, "rgba");
  if (selected.color != nullptr && selected.color->size != 4) {
    return absl::InvalidArgumentError(
        absl::StrCat(std::string(name), ": field ", selected.color->name,
                     " must be a packed 4-byte colour"));
  }
  return selected;
}

// Points laid out one after another, as binary data is (and compressed
// data once transposed): decoded as a little-endian PointCloud2 of the
// selected fields.
absl::StatusOr<PointCloud> DecodePoints(const PcdLayout& layout,
                                        const Selected& selected,
                                        std::string_view data) {
  PointCloud2Layout points;
  points.width = static_cast<uint32_t>(layout.width);
  points.height = static_cast<uint32_t>(layout.height);
  points.point_step = static_cast<uint32_t>(layout.point_bytes);
  points.row_step = points.point_step * points.width;
  const uint32_t coordinate =
      selected.axes[0]->size == 8 ? PointField::kFloat64 : PointField::kFloat32;
  const char* axis_names[3] = {"x", "y", "z"};
  for (int axis = 0; axis < 3; ++axis) {
    points.fields.push_back({axis_names[axis],
                             static_cast<uint32_t>(selected.axes[axis]->offset),
                             coordinate, 1});
  }
  if (selected.color != nullptr) {
    // Packed bits, whatever the declared type: read as UINT32.
    points.fields.push_back({"rgb",
                             static_cast<uint32_t>(selected.color->offset),
                             PointField::kUint32, 1});
  }
  return DecodePointCloud2(points, data, std::numeric_limits<uint64_t>::max());
}

absl::StatusOr<std::string_view> BinaryData(const PcdLayout& layout,
                                            std::string_view bytes,
                                            std::string_view name) {
  const std::string_view data = bytes.substr(layout.data_offset);
  if (layout.point_bytes * layout.points > data.size()) {
    return Bad(name, "binary data is shorter than POINTS declares");
  }
  return data.substr(0, layout.point_bytes * layout.points);
}

// binary_compressed: two little-endian 32-bit sizes, then LZF data that
// expands to each field's values for all points, field after field.
absl::StatusOr<std::string> CompressedData(const PcdLayout& layout,
                                           std::string_view bytes,
                                           std::string_view name) {
  std::string_view data = bytes.substr(layout.data_offset);
  if (data.size() < 8) return Bad(name, "compressed data has no sizes");
  uint32_t sizes[2];
  std::memcpy(sizes, data.data(), sizeof(sizes));
  if constexpr (std::endian::native == std::endian::big) {
    for (uint32_t& size : sizes) size = __builtin_bswap32(size);
  }
  const uint64_t compressed = sizes[0], expanded = sizes[1];
  data.remove_prefix(8);
  if (compressed > data.size()) {
    return Bad(name, "compressed data is shorter than its size declares");
  }
  if (expanded != layout.point_bytes * layout.points) {
    return Bad(name, absl::StrCat("compressed data expands to ", expanded,
                                  " bytes; POINTS × the fields need ",
                                  layout.point_bytes * layout.points));
  }
  // LZF expands 3 bytes to at most 264: a larger claim is refused before
  // anything is allocated for it.
  if (expanded > 88 * (compressed + 1)) {
    return Bad(name, "compressed data cannot expand to the size it declares");
  }
  std::optional<std::string> fields =
      DecompressLzf(data.substr(0, compressed), expanded);
  if (!fields) return Bad(name, "compressed data is corrupt");
  std::string points(fields->size(), '\0');
  for (const PcdField& field : layout.fields) {
    const uint64_t field_bytes = field.size * field.count;
    const char* from = fields->data() + layout.points * field.offset;
    for (uint64_t point = 0; point < layout.points; ++point) {
      std::memcpy(points.data() + point * layout.point_bytes + field.offset,
                  from + point * field_bytes, field_bytes);
    }
  }
  return points;
}

absl::StatusOr<PointCloud> DecodeAscii(const PcdLayout& layout,
                                       const Selected& selected,
                                       std::string_view bytes,
                                       std::string_view name) {
  const uint64_t values_per_point = layout.values_per_point;
  const std::string_view data = bytes.substr(layout.data_offset);
  // A value takes at least one character and one blank: a longer claim is
  // refused before anything is allocated for it.
  if (layout.points > data.size() / (2 * values_per_point) + 1) {
    return Bad(name, "ascii data has fewer lines than POINTS declares");
  }
  const uint64_t axes[3] = {selected.axes[0]->word, selected.axes[1]->word,
                            selected.axes[2]->word};
  const uint64_t color = selected.color != nullptr ? selected.color->word : 0;
  PointCloud cloud;
  cloud.xyz.resize(3 * layout.points);
  if (selected.color != nullptr) cloud.rgb.resize(3 * layout.points);
  LineCursor lines(data);
  for (uint64_t point = 0; point < layout.points; ++point) {
    const std::optional<std::string_view> line = NextDataLine(lines);
    if (!line)
      return Bad(name, "ascii data has fewer lines than POINTS declares");
    const std::vector<std::string_view> words = Words(*line);
    if (words.size() != values_per_point) {
      return Bad(name,
                 absl::StrCat("ascii point ", point + 1, " has ", words.size(),
                              " values; the fields need ", values_per_point));
    }
    for (std::string_view word : words) {
      if (!ParseNumber<double>(word)) {
        return Bad(name, absl::StrCat("ascii point ", point + 1,
                                      " has a value that is not a number"));
      }
    }
    for (int axis = 0; axis < 3; ++axis) {
      // Every word is a number (checked above).
      cloud.xyz[3 * point + axis] = *ParseCoordinate(words[axes[axis]]);
    }
    if (selected.color == nullptr) continue;
    // A float field holds the colour's bits; an integer one its value.
    uint32_t packed;
    if (selected.color->type == 'F') {
      packed = std::bit_cast<uint32_t>(
          ParseNumber<float>(words[color]).value_or(0.0f));
    } else {
      const double value = *ParseNumber<double>(words[color]);
      if (!(value >= -2147483648.0 && value <= 4294967295.0)) {
        return Bad(name, absl::StrCat("ascii point ", point + 1, "'s ",
                                      selected.color->name,
                                      " is not a 32-bit colour"));
      }
      packed = static_cast<uint32_t>(static_cast<int64_t>(value));
    }
    cloud.rgb[3 * point] = static_cast<uint8_t>(packed >> 16);
    cloud.rgb[3 * point + 1] = static_cast<uint8_t>(packed >> 8);
    cloud.rgb[3 * point + 2] = static_cast<uint8_t>(packed);
  }
  return cloud;
}

}  // namespace

absl::StatusOr<SceneCloud> ReadPcd(std::string_view bytes,
                                   std::string_view name) {
  absl::StatusOr<PcdLayout> layout = ParseHeader(bytes, name);
  if (!layout.ok()) return layout.status();
  absl::StatusOr<Selected> selected = Select(*layout, name);
  if (!selected.ok()) return selected.status();
  absl::StatusOr<PointCloud> points;
  if (layout->mode == "ascii") {
    points = DecodeAscii(*layout, *selected, bytes, name);
  } else if (layout->mode == "binary") {
    absl::StatusOr<std::string_view> data = BinaryData(*layout, bytes, name);
    if (!data.ok()) return data.status();
    points = DecodePoints(*layout, *selected, *data);
  } else {
    absl::StatusOr<std::string> data = CompressedData(*layout, bytes, name);
    if (!data.ok()) return data.status();
    points = DecodePoints(*layout, *selected, *data);
  }
  if (!points.ok()) return points.status();
  SceneCloud scene;
  scene.points = *std::move(points);
  scene.width = static_cast<uint32_t>(layout->width);
  scene.height = static_cast<uint32_t>(layout->height);
  return scene;
}

}  // namespace objmem
