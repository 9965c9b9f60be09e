// teach_and_recognize: the smallest objmem client. It makes two objects in
// code (a red box and a blue cylinder), teaches each to a running
// objmem-server under its name, recognizes a jittered copy of each, and
// prints "taught recognized" per object:
//
//   $ teach_and_recognize --server 127.0.0.1:50051
//   box box
//   cylinder cylinder
//
// It links the client library only: the generated objmem.v1 code, gRPC and
// the plain PointCloud (no PCL, Eigen or SQLite). Exit code 0 when every
// object is recognized as taught, 1 otherwise or on an error.
#include <cmath>
#include <cstring>
#include <iostream>
#include <random>
#include <string>

#include "client/memory_client.h"

namespace {

constexpr double kPi = 3.14159265358979323846;

void AddPoint(objmem::PointCloud& cloud, double x, double y, double z,
              const uint8_t rgb[3]) {
  cloud.xyz.insert(
      cloud.xyz.end(),
      {static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)});
  cloud.rgb.insert(cloud.rgb.end(), rgb, rgb + 3);
}

// The surface of a 12 x 8 x 5 cm box, sampled on a 5 mm grid.
objmem::PointCloud Box() {
  const uint8_t red[3] = {200, 30, 30};
  const double size[3] = {0.12, 0.08, 0.05};
  objmem::PointCloud cloud;
  const double step = 0.005;
  for (int face = 0; face < 6; ++face) {
    const int axis = face / 2;  // the face's normal
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (double a = 0; a <= size[u] + 1e-9; a += step) {
      for (double b = 0; b <= size[v] + 1e-9; b += step) {
        double p[3];
        p[axis] = face % 2 == 0 ? 0 : size[axis];
        p[u] = a;
        p[v] = b;
        AddPoint(cloud, p[0], p[1], p[2], red);
      }
    }
  }
  return cloud;
}

// The side of a cylinder 3 cm in radius and 15 cm tall.
objmem::PointCloud Cylinder() {
  const uint8_t blue[3] = {30, 60, 200};
  objmem::PointCloud cloud;
  for (int ring = 0; ring <= 30; ++ring) {
    for (int i = 0; i < 60; ++i) {
      const double angle = 2 * kPi * i / 60;
      AddPoint(cloud, 0.03 * std::cos(angle), 0.03 * std::sin(angle),
               0.005 * ring, blue);
    }
  }
  return cloud;
}

// The same object seen again: every point moved by up to 1 mm, the whole
// turned by 20 degrees about z.
objmem::PointCloud Jittered(const objmem::PointCloud& cloud, uint32_t seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<float> noise(-0.001f, 0.001f);
  const double c = std::cos(kPi / 9), s = std::sin(kPi / 9);
  objmem::PointCloud copy = cloud;
  for (size_t i = 0; i < copy.size(); ++i) {
    float* p = &copy.xyz[3 * i];
    const double x = p[0], y = p[1];
    p[0] = static_cast<float>(c * x - s * y) + noise(random);
    p[1] = static_cast<float>(s * x + c * y) + noise(random);
    p[2] += noise(random);
  }
  return copy;
}

}  // namespace

int main(int argc, char** argv) {
  std::string server = "127.0.0.1:50051";
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--server") == 0 && i + 1 < argc) {
      server = argv[++i];
    } else {
      std::cerr << "usage: teach_and_recognize [--server HOST:PORT]\n";
      return 2;
    }
  }
  objmem::client::MemoryClient client(server, "teach-and-recognize-example");
  if (absl::Status serving = client.WaitUntilServing(std::chrono::seconds(10));
      !serving.ok()) {
    std::cerr << server << ": " << serving << "\n";
    return 1;
  }
  const std::pair<std::string, objmem::PointCloud> objects[] = {
      {"box", Box()}, {"cylinder", Cylinder()}};
  for (const auto& [label, cloud] : objects) {
    absl::StatusOr<int64_t> taught = client.Teach(label, cloud);
    if (!taught.ok()) {
      std::cerr << "teach " << label << ": " << taught.status() << "\n";
      return 1;
    }
  }
  bool all_right = true;
  uint32_t seed = 1;
  for (const auto& [label, cloud] : objects) {
    absl::StatusOr<objmem::v1::RecognizeResponse> answer =
        client.Recognize(Jittered(cloud, seed++));
    if (!answer.ok()) {
      std::cerr << "recognize " << label << ": " << answer.status() << "\n";
      return 1;
    }
    const std::string recognized = answer->known() ? answer->label() : "?";
    std::cout << label << " " << recognized << "\n";
    all_right = all_right && recognized == label;
  }
  return all_right ? 0 : 1;
}
