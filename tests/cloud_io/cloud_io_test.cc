#include "cloud_io/cloud_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "absl/strings/str_cat.h"
#include "recognition/cloud_validation.h"
#include "tests/test_data.h"

namespace objmem {
namespace {

class CloudIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("objmem_cloud_io_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }

  std::filesystem::path dir_;
};

TEST_F(CloudIoTest, LoadsTheBinaryDatasetFormat) {
  absl::StatusOr<PointCloud> cloud =
      LoadPointCloudFile(testing::SampleDataDir() + "/cup/cup_0.pcd");
  ASSERT_TRUE(cloud.ok()) << cloud.status();
  EXPECT_EQ(cloud->size(), 701u);
  EXPECT_EQ(cloud->rgb.size(), 3 * 701u);
}

// A real sensor file: organized, with NaNs, packed rgba and extra fields.
TEST_F(CloudIoTest, LoadsSensorFilesWithExtraFields) {
  const std::string path =
      Write("sensor.pcd",
            "# .PCD v0.7\n"
            "VERSION 0.7\n"
            "FIELDS x y z rgba imX imY normal_x normal_y normal_z curvature\n"
            "SIZE 4 4 4 4 4 4 4 4 4 4\n"
            "TYPE F F F U F F F F F F\n"
            "COUNT 1 1 1 1 1 1 1 1 1 1\n"
            "WIDTH 2\nHEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA ascii\n"
            "0.1 0.2 0.3 4278255360 10 20 0 0 1 0\n"
            "nan nan nan 0 11 20 0 0 1 0\n"
            "0.4 0.5 0.6 4294901760 10 21 0 0 1 0\n"
            "0.7 0.8 0.9 4278190335 11 21 0 0 1 0\n");
  absl::StatusOr<PointCloud> cloud = LoadPointCloudFile(path);
  ASSERT_TRUE(cloud.ok()) << cloud.status();
  ASSERT_EQ(cloud->size(), 4u);
  EXPECT_FLOAT_EQ(cloud->xyz[0], 0.1f);
  EXPECT_FLOAT_EQ(cloud->xyz[11], 0.9f);
  // 0xFF00FF00 is green, 0xFFFF0000 red, 0xFF0000FF blue.
  EXPECT_EQ(cloud->rgb[1], 255);
  EXPECT_EQ(cloud->rgb[6], 255);
  EXPECT_EQ(cloud->rgb[11], 255);
  EXPECT_EQ(cloud->rgb[0], 0);
}

TEST_F(CloudIoTest, LoadsCloudsWithoutColour) {
  const std::string path =
      Write("xyz.pcd",
            "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
            "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3\n4 5 6\n");
  absl::StatusOr<PointCloud> cloud = LoadPointCloudFile(path);
  ASSERT_TRUE(cloud.ok()) << cloud.status();
  EXPECT_EQ(cloud->size(), 2u);
  EXPECT_FALSE(cloud->has_color());
}

TEST_F(CloudIoTest, LoadsPlyWithColourProperties) {
  const std::string path =
      Write("view.ply",
            "ply\nformat ascii 1.0\nelement vertex 3\n"
            "property float x\nproperty float y\nproperty float z\n"
            "property float nx\nproperty float ny\nproperty float nz\n"
            "property uchar red\nproperty uchar green\nproperty uchar blue\n"
            "end_header\n"
            "0 0 0 0 0 1 255 0 0\n1 0 0 0 0 1 0 255 0\n0 1 0 0 0 1 0 0 255\n");
  absl::StatusOr<PointCloud> cloud = LoadPointCloudFile(path);
  ASSERT_TRUE(cloud.ok()) << cloud.status();
  ASSERT_EQ(cloud->size(), 3u);
  EXPECT_FLOAT_EQ(cloud->xyz[3], 1.0f);
  ASSERT_TRUE(cloud->has_color());
  EXPECT_EQ(cloud->rgb[0], 255);
  EXPECT_EQ(cloud->rgb[4], 255);
  EXPECT_EQ(cloud->rgb[8], 255);
}

TEST_F(CloudIoTest, MissingFileIsNotFound) {
  absl::StatusOr<PointCloud> cloud =
      LoadPointCloudFile((dir_ / "none.pcd").string());
  EXPECT_EQ(cloud.status().code(), absl::StatusCode::kNotFound);
}

TEST_F(CloudIoTest, GarbageIsInvalidArgument) {
  const std::string path =
      Write("garbage.pcd", "this is not a point cloud\n\x01\x02");
  absl::StatusOr<PointCloud> cloud = LoadPointCloudFile(path);
  EXPECT_EQ(cloud.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(cloud.status().message().find(path), std::string::npos);
}

TEST_F(CloudIoTest, ReceivedBytesParseAsTheFileWould) {
  const std::string path = testing::SampleDataDir() + "/cup/cup_0.pcd";
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)),
                          std::istreambuf_iterator<char>());
  absl::StatusOr<PointCloud> parsed = ParsePointCloudFile(bytes, "body");
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  EXPECT_EQ(parsed->xyz, LoadPointCloudFile(path)->xyz);
  EXPECT_EQ(parsed->rgb, LoadPointCloudFile(path)->rgb);

  absl::StatusOr<PointCloud> ply = ParsePointCloudFile(
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n1 2 3\n",
      "body");
  ASSERT_TRUE(ply.ok()) << ply.status();
  EXPECT_EQ(ply->xyz, (std::vector<float>{1, 2, 3}));

  // Errors name the upload, not the temporary file, which is gone.
  absl::StatusOr<PointCloud> garbage =
      ParsePointCloudFile("this is not a point cloud\n\x01", "upload.bin");
  EXPECT_EQ(garbage.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(garbage.status().message().substr(0, 11), "upload.bin:")
      << garbage.status();
  EXPECT_EQ(garbage.status().message().find("objmem-cloud-"),
            std::string::npos);
}

TEST_F(CloudIoTest, InconsistentHeadersAreInvalidArgument) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\n"
       "POINTS 1\nDATA ascii\n1 2 3\n",
       "same fields"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 2\n"
       "POINTS 3\nDATA ascii\n1 2 3\n",
       "WIDTH x HEIGHT"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 9\nHEIGHT 1\n"
       "POINTS 9\nDATA binary\nabc",
       "shorter"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\n"
       "POINTS 1\nDATA zip\n",
       "DATA must be"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 -4 4\nTYPE F F F\nWIDTH 1\n", "SIZE"},
      // Found by cloud_file_fuzzer: PCL reads freed memory on a bad TYPE.
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F Q\nWIDTH 1\nHEIGHT 1\n"
       "POINTS 1\nDATA ascii\n1 2 3\n",
       "TYPE values"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 3\nTYPE F F F\nWIDTH 1\nHEIGHT 1\n"
       "POINTS 1\nDATA ascii\n1 2 3\n",
       "SIZE must be"},
      // Found by cloud_file_fuzzer: PCL's ascii reader crashes on short lines.
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\n"
       "POINTS 2\nDATA ascii\n1 2 3\n4 5\n",
       "point 2 has 2 values"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\n"
       "POINTS 2\nDATA ascii\n1 2 3\n",
       "fewer lines"},
      // Found by cloud_file_fuzzer: a second FIELDS line and control bytes
      // in the first made PCL read freed memory.
      {"VERSION 0.7\nFIELDS x y z r\x97\xff\nFIELDS x y z\nSIZE 4 4 4\n",
       "not printable"},
      {"VERSION 0.7\nFIELDS x y z\nFIELDS x y z\nSIZE 4 4 4\n",
       "FIELDS appears twice"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\n"
       "POINTS 1\nDATA ascii\n1 2 x3\n",
       "not a number"},
  };
  for (const auto& [text, needle] : cases) {
    absl::StatusOr<PointCloud> cloud =
        LoadPointCloudFile(Write("bad.pcd", text));
    EXPECT_EQ(cloud.status().code(), absl::StatusCode::kInvalidArgument)
        << needle;
    EXPECT_NE(cloud.status().message().find(needle), std::string::npos)
        << cloud.status();
  }
}

// PLY headers PCL's reader would abort on (found by cloud_file_fuzzer) or
// misread: a clean InvalidArgument naming the problem instead.
TEST_F(CloudIoTest, BadPlyHeadersAreInvalidArgument) {
  const std::string xyz =
      "property float x\nproperty float y\nproperty float z\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"ply\nformat ascii 1.0\nelement vertex 1\n" + xyz +
           "property uchar green\nproperty uchar blue\nend_header\n"
           "0 0 0 1 1\n",
       "red, green and blue"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty uchar red\n"
       "end_header\n1\n",
       "float property x"},
      {"ply\nformat binary_little_endian 1.0\nelement vertex 5\n" + xyz +
           "end_header\nabc",
       "shorter"},
      {"ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int "
       "vertex_indices\nend_header\n",
       "first element must be vertex"},
      {"ply\nformat ascii 1.0\nelement vertex 1\n" + xyz + xyz + "end_header\n",
       "appears twice"},
      {"ply\nformat zip 1.0\n", "format must be"},
      {"ply\nformat ascii 1.0\nelement vertex 1\n" + xyz +
           "property uchar red*property uchar green\nend_header\n",
       "property line"},
  };
  for (const auto& [text, needle] : cases) {
    absl::StatusOr<PointCloud> cloud =
        LoadPointCloudFile(Write("bad.ply", text));
    EXPECT_EQ(cloud.status().code(), absl::StatusCode::kInvalidArgument)
        << needle;
    EXPECT_NE(cloud.status().message().find(needle), std::string::npos)
        << cloud.status();
  }
}

// ASCII values the readers cannot take name the point and the problem.
TEST_F(CloudIoTest, BadAsciiValuesAreInvalidArgument) {
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
      "property float y\nproperty float z\nproperty uchar red\n"
      "property uchar green\nproperty uchar blue\nend_header\n";
  const std::string pcd =
      "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\n"
      "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {ply + "1 2 3 10 20 300\n", "ascii vertex 1 has a colour channel"},
      {ply + "1 2 x 10 20 30\n", "ascii vertex 1 has a coordinate that is not"},
      {ply + "1 2 3 10 20\n", "ascii vertex 1 has 5 values"},
      {ply, "fewer lines than the vertices"},
      {pcd + "1 2 3 1e12\n", "ascii point 1's rgb is not a 32-bit colour"},
  };
  for (const auto& [text, needle] : cases) {
    absl::StatusOr<PointCloud> cloud = ParsePointCloudFile(text, "ascii");
    EXPECT_EQ(cloud.status().code(), absl::StatusCode::kInvalidArgument)
        << needle;
    EXPECT_NE(cloud.status().message().find(needle), std::string::npos)
        << cloud.status();
  }
}

// Found by cloud_file_fuzzer: PCL's binary reader crashed on this header
// with arbitrary point bytes; objmem reads binary data itself.
TEST_F(CloudIoTest, BinaryDataOfAnyBitsLoads) {
  std::string bytes;
  for (int i = 0; i < 36 * 16; ++i) bytes.push_back(static_cast<char>(i * 37));
  const std::string path =
      Write("bits.pcd",
            "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\n"
            "COUNT 1 1 1 1\nWIDTH 36\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
            "POINTS 36\nDATA binary\n" +
                bytes);
  absl::StatusOr<PointCloud> cloud = LoadPointCloudFile(path);
  ASSERT_TRUE(cloud.ok()) << cloud.status();
  EXPECT_EQ(cloud->size(), 36u);
  float first;
  std::memcpy(&first, bytes.data(), sizeof(first));
  EXPECT_EQ(std::memcmp(&cloud->xyz[0], &first, sizeof(first)), 0);
  EXPECT_EQ(cloud->rgb[0], static_cast<uint8_t>(bytes[14]));  // r of 0xAARRGGBB
}

TEST_F(CloudIoTest, TruncatedBinaryIsInvalidArgument) {
  std::ifstream in(testing::SampleDataDir() + "/cup/cup_0.pcd",
                   std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  const std::string path =
      Write("truncated.pcd", bytes.substr(0, bytes.size() / 3));
  EXPECT_EQ(LoadPointCloudFile(path).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST_F(CloudIoTest, FieldsWithoutXyzAreRejected) {
  const std::string path = Write(
      "normals.pcd",
      "VERSION 0.7\nFIELDS normal_x normal_y normal_z\nSIZE 4 4 4\nTYPE F F F\n"
      "COUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n0 0 1\n");
  absl::StatusOr<PointCloud> cloud = LoadPointCloudFile(path);
  EXPECT_EQ(cloud.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(cloud.status().message().find("x, y and z"), std::string::npos);
}

// binary_compressed by hand: the sizes, then LZF (here one literal run)
// expanding to each field's values for all points, field after field.
TEST_F(CloudIoTest, CompressedDataIsReadAndItsLiesRefused) {
  const auto file = [](uint32_t compressed, uint32_t expanded,
                       const std::string& lzf, int points = 2) {
    std::string sizes(8, '\0');
    std::memcpy(sizes.data(), &compressed, 4);
    std::memcpy(sizes.data() + 4, &expanded, 4);
    return absl::StrCat(
        "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH ", points,
        "\nHEIGHT 1\nPOINTS ", points, "\nDATA binary_compressed\n", sizes,
        lzf);
  };
  // x of both points, then y, then z: 1 2 | 3 4 | 5 6.
  std::string values;
  for (float v : {1.0f, 2.0f, 3.0f, 4.0f, 5.0f, 6.0f}) {
    values.append(reinterpret_cast<const char*>(&v), sizeof(v));
  }
  const std::string literal = std::string(1, '\x17') + values;  // 24 bytes
  absl::StatusOr<PointCloud> cloud =
      ParsePointCloudFile(file(25, 24, literal), "lzf");
  ASSERT_TRUE(cloud.ok()) << cloud.status();
  EXPECT_EQ(cloud->xyz, (std::vector<float>{1, 3, 5, 2, 4, 6}));

  const std::vector<std::pair<std::string, std::string>> lies = {
      {file(25, 48, literal), "expands to 48 bytes"},
      {file(99, 24, literal), "shorter than its size"},
      {file(25, 24, literal.substr(0, 20)), "shorter than its size"},
      // A reference 2 bytes back with nothing written yet.
      {file(3, 24, std::string("\x20\x01\x00", 3)), "corrupt"},
      // 12 MB claimed of 2 bytes: refused before it is allocated.
      {file(2, 12'000'000, std::string(2, '\0'), 1'000'000), "cannot expand"},
      {file(25, 24, literal).substr(0, file(0, 0, "").size() - 4), "no sizes"},
  };
  for (const auto& [bytes, needle] : lies) {
    absl::StatusOr<PointCloud> bad = ParsePointCloudFile(bytes, "lzf");
    EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument)
        << needle;
    EXPECT_NE(bad.status().message().find(needle), std::string::npos)
        << bad.status();
  }
}

// Double coordinates (F 8 in PCD, double in PLY, either byte order) are
// read as the floats a cloud keeps.
TEST_F(CloudIoTest, DoubleCoordinatesAndBigEndianPlyLoad) {
  std::string doubles;
  for (double v : {0.25, -1.5, 1e300}) {
    doubles.append(reinterpret_cast<const char*>(&v), sizeof(v));
  }
  absl::StatusOr<PointCloud> pcd = ParsePointCloudFile(
      "VERSION 0.7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nWIDTH 1\n"
      "HEIGHT 1\nPOINTS 1\nDATA binary\n" +
          doubles,
      "doubles");
  ASSERT_TRUE(pcd.ok()) << pcd.status();
  EXPECT_EQ(pcd->xyz[0], 0.25f);
  EXPECT_EQ(pcd->xyz[1], -1.5f);
  EXPECT_TRUE(std::isinf(pcd->xyz[2]));  // beyond float: dropped later

  std::string big;
  for (float v : {1.0f, 2.0f, 3.0f}) {
    uint32_t bits;
    std::memcpy(&bits, &v, 4);
    bits = __builtin_bswap32(bits);
    big.append(reinterpret_cast<const char*>(&bits), 4);
  }
  big += "\x0a\x14\x1e";
  absl::StatusOr<PointCloud> ply = ParsePointCloudFile(
      "ply\nformat binary_big_endian 1.0\nelement vertex 1\n"
      "property float x\nproperty float y\nproperty float z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      "end_header\n" +
          big,
      "big");
  ASSERT_TRUE(ply.ok()) << ply.status();
  EXPECT_EQ(ply->xyz, (std::vector<float>{1, 2, 3}));
  EXPECT_EQ(ply->rgb, (std::vector<uint8_t>{10, 20, 30}));
}

TEST_F(CloudIoTest, UnsupportedExtensionIsRejected) {
  const std::string path = Write("view.obj", "v 0 0 0\n");
  EXPECT_EQ(LoadPointCloudFile(path).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace objmem
