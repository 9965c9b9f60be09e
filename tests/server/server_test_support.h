#ifndef OBJMEM_TESTS_SERVER_SERVER_TEST_SUPPORT_H_
#define OBJMEM_TESTS_SERVER_SERVER_TEST_SUPPORT_H_

#include <sys/types.h>

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "client/memory_client.h"
#include "cloud/point_cloud.h"
#include "cloud/scene_cloud.h"
#include "objmem/v1/perceptual_memory.pb.h"
#include "server/objmem_server.h"
#include "tests/point_cloud2_encoding.h"
#include "tests/test_data.h"

namespace objmem::testing {

// A committed sample view (tests/data/CATEGORY/CATEGORY_I.pcd).
PointCloud SampleCloud(const std::string& category, int index);

// An in-process server on 127.0.0.1 with an OS-chosen port over an SQLite
// memory in `data_dir`, the rest of `options` as given, returned once it
// has loaded its memory; its start's or its load's error otherwise.
absl::StatusOr<std::unique_ptr<server::ObjmemServer>> StartLoadedServer(
    server::ServerOptions options, const std::string& data_dir);

// One frame of tracking session `session` at `stamp`: the frame's points
// packed on the wire, with its width and height when it is organized.
v1::TrackFrameRequest TrackFrameOf(const SceneCloud& frame,
                                   const std::string& session, double stamp);

// `cloud` as a request's PointCloud.ros, laid out as `encoding` says.
v1::PointCloud RosCloud(const PointCloud& cloud, const Encoding& encoding);

// An objmem-server process (the real binary) on 127.0.0.1 with an OS-chosen
// port, unless `flags` has its own --listen. The destructor kills it if it is
// still running.
class ServerProcess {
 public:
  // With `run_as`, the server runs as that user id (and group id), which
  // needs a root test. With --database among the flags, `data_dir` only
  // names the port and log files (DATA_DIR.port, DATA_DIR.log).
  ServerProcess(const std::string& data_dir,
                std::vector<std::string> flags = {},
                std::optional<uid_t> run_as = std::nullopt);
  ~ServerProcess();
  // Waits for the port file; the address is then known. False at once
  // when the server exits first (Stop still gives its exit code).
  bool WaitForPort(std::chrono::milliseconds timeout);
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  // Sends `signal` and waits for the exit; returns the exit code, or 128 + n
  // for death by signal n.
  int Stop(int signal, std::chrono::milliseconds timeout);
  const std::string& log_path() const { return log_path_; }

 private:
  pid_t pid_ = -1;
  int port_ = 0;
  std::string port_file_;
  std::string log_path_;
};

}  // namespace objmem::testing

#endif  // OBJMEM_TESTS_SERVER_SERVER_TEST_SUPPORT_H_
