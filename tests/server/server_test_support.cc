#include "tests/server/server_test_support.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <random>
#include <thread>

#include "objmem/cloud_proto.h"
#include "tests/test_data.h"

namespace objmem::testing {

v1::TrackFrameRequest TrackFrameOf(const SceneCloud& frame,
                                   const std::string& session, double stamp) {
  v1::TrackFrameRequest request;
  request.set_session(session);
  request.set_stamp(stamp);
  *request.mutable_scene()->mutable_cloud() = CloudToProto(frame.points);
  if (frame.organized()) {
    request.mutable_scene()->set_width(frame.width);
    request.mutable_scene()->set_height(frame.height);
  }
  return request;
}

v1::PointCloud RosCloud(const PointCloud& cloud, const Encoding& encoding) {
  auto [layout, data] = Encode(cloud, encoding);
  v1::PointCloud proto;
  v1::PointCloud2& ros = *proto.mutable_ros();
  ros.set_height(layout.height);
  ros.set_width(layout.width);
  ros.set_is_bigendian(layout.is_bigendian);
  ros.set_point_step(layout.point_step);
  ros.set_row_step(layout.row_step);
  ros.set_data(std::move(data));
  for (const PointField& field : layout.fields) {
    v1::PointField& out = *ros.add_fields();
    out.set_name(field.name);
    out.set_offset(field.offset);
    out.set_datatype(field.datatype);
    out.set_count(field.count);
  }
  return proto;
}

absl::StatusOr<std::unique_ptr<server::ObjmemServer>> StartLoadedServer(
    server::ServerOptions options, const std::string& data_dir) {
  options.listen = "127.0.0.1:0";
  options.storage.data_dir = data_dir;
  absl::StatusOr<std::unique_ptr<server::ObjmemServer>> started =
      server::ObjmemServer::Start(options);
  if (!started.ok()) return started.status();
  if (absl::Status loaded = (*started)->WaitUntilLoaded(); !loaded.ok()) {
    return loaded;
  }
  return started;
}

PointCloud SampleCloud(const std::string& category, int index) {
  return LoadView(SampleDataDir() + "/" + category + "/" + category + "_" +
                  std::to_string(index) + ".pcd");
}

ServerProcess::ServerProcess(const std::string& data_dir,
                             std::vector<std::string> flags,
                             std::optional<uid_t> run_as) {
  port_file_ = data_dir + ".port";
  log_path_ = data_dir + ".log";
  std::filesystem::remove(port_file_);
  std::vector<std::string> args = {OBJMEM_SERVER_BINARY, "--port-file",
                                   port_file_};
  if (std::find(flags.begin(), flags.end(), "--database") == flags.end()) {
    args.insert(args.end(), {"--data-dir", data_dir});
  }
  if (std::find(flags.begin(), flags.end(), "--listen") == flags.end()) {
    args.insert(args.end(), {"--listen", "127.0.0.1:0"});
  }
  args.insert(args.end(), flags.begin(), flags.end());
  pid_ = fork();
  if (pid_ == 0) {
    const int log =
        open(log_path_.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    dup2(log, STDOUT_FILENO);
    dup2(log, STDERR_FILENO);
    if (run_as && (setgid(*run_as) != 0 || setuid(*run_as) != 0)) _exit(126);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
}

ServerProcess::~ServerProcess() {
  if (pid_ > 0) Stop(SIGKILL, std::chrono::seconds(10));
}

bool ServerProcess::WaitForPort(std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    std::ifstream in(port_file_);
    if (in >> port_ && port_ > 0) return true;
    // A server that exited will never listen (left unreaped for Stop).
    siginfo_t info{};
    if (waitid(P_PID, static_cast<id_t>(pid_), &info,
               WEXITED | WNOHANG | WNOWAIT) == 0 &&
        info.si_pid == pid_) {
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

int ServerProcess::Stop(int signal, std::chrono::milliseconds timeout) {
  if (pid_ <= 0) return -1;
  kill(pid_, signal);
  const auto until = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  while (waitpid(pid_, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > until) {
      kill(pid_, SIGKILL);
      waitpid(pid_, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  pid_ = -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace objmem::testing
