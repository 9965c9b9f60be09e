#include "cli/memory_commands.h"

#include <google/protobuf/util/json_util.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "cli/credential_options.h"
#include "cli/scene_flags.h"
#include "client/memory_client.h"
#include "cloud/float_text.h"
#include "cloud_io/cloud_io.h"
#include "http/json_mapping.h"
#include "memory/search_parameters.h"
#include "memory/worker_pool.h"
#include "objmem/loopback_address.h"
#include "objmem/scene_options_proto.h"
#include "tracking/tracker_options.h"

namespace objmem::cli {
namespace {

using nlohmann::json;

// --top-k's help, with the memory's range and default (the server checks
// it; unset, the request leaves it to the server).
std::string TopKHelp(const std::string& what) {
  return absl::StrCat(what, " (1 to ", kMaxNeighbours,
                      "; unset: ", kDefaultNeighbours, ")");
}

absl::StatusOr<PointCloud> Load(const std::string& path) {
  return LoadPointCloudFile(path);
}

json NeighboursJson(const v1::RecognizeResponse& r) {
  json out = json::array();
  for (const v1::Neighbour& n : r.neighbours()) {
    out.push_back({{"instance_id", n.instance_id()},
                   {"label", n.label()},
                   {"distance", JsonFloat(n.distance())}});
  }
  return out;
}

// Per object: label (or "unknown"), distance, centroid, box size, points,
// recognition id; the plane or the reason first.
void PrintScene(const std::string& file, const v1::RecognizeSceneResponse& r,
                bool points) {
  if (r.has_plane()) {
    const auto& c = r.plane().coefficients();
    // The table's spread about its plane (which sets the band's floor),
    // its least and most over the ranges it was seen at.
    const auto& spread = r.plane().noise().spread();
    const auto [least, most] =
        std::minmax_element(spread.begin(), spread.end());
    std::printf(
        "%s\tplane %.3f %.3f %.3f %.3f\t%lld points\tspread %.2f to %.2f "
        "mm\t%d objects\n",
        file.c_str(), c.Get(0), c.Get(1), c.Get(2), c.Get(3),
        static_cast<long long>(r.plane().inlier_count()),
        spread.empty() ? 0.0 : 1000 * *least,
        spread.empty() ? 0.0 : 1000 * *most, r.objects_size());
  } else {
    std::printf("%s\tno plane\n", file.c_str());
  }
  if (!r.reason().empty())
    std::printf("%s\t%s\n", file.c_str(), r.reason().c_str());
  for (const v1::SceneObject& o : r.objects()) {
    const v1::RecognizeResponse& k = o.recognition();
    std::printf(
        "%s\t%s\t%.4f\tat %.3f %.3f %.3f\tbox %.3f x %.3f x %.3f\t%lld "
        "points\t%s\n",
        file.c_str(), k.known() ? k.label().c_str() : "unknown", k.distance(),
        o.centroid().x(), o.centroid().y(), o.centroid().z(),
        o.box_extents().x(), o.box_extents().y(), o.box_extents().z(),
        static_cast<long long>(o.point_count()), k.recognition_id().c_str());
    if (points) {
      std::string indices;
      for (uint32_t i : o.point_indices()) absl::StrAppend(&indices, " ", i);
      std::printf("%s\tindices%s\n", file.c_str(), indices.c_str());
    }
  }
  if (r.objects_not_recognized() > 0) {
    std::printf("%s\t%d more objects not recognized (--max-objects)\n",
                file.c_str(), r.objects_not_recognized());
  }
}

}  // namespace

void AddMemoryCommands(CLI::App& app, std::function<int()>& run) {
  // teach --label NAME FILE...
  {
    auto c = std::make_shared<Connection>();
    auto label = std::make_shared<std::string>();
    auto files = std::make_shared<std::vector<std::string>>();
    CLI::App* cmd = app.add_subcommand("teach", "Teach views under a category");
    AddConnectionOptions(*cmd, *c);
    cmd->add_option("--label", *label, "the category")->required();
    cmd->add_option("files", *files, ".pcd or .ply files")->required();
    cmd->callback([=, &run] {
      run = [=] {
        client::MemoryClient client = Connect(*c);
        json out = json::array();
        int failures = 0;
        for (const std::string& file : *files) {
          absl::StatusOr<PointCloud> cloud = Load(file);
          absl::StatusOr<int64_t> id =
              cloud.ok() ? client.Teach(*label, *cloud) : cloud.status();
          if (!id.ok()) {
            failures += Fail("teach", id.status(), file);
            continue;
          }
          if (c->json) {
            out.push_back({{"file", file},
                           {"instance_id", *id},
                           {"memory_version", client.memory_version()}});
          } else {
            std::cout << file << "\t" << *id << "\n";
          }
        }
        if (c->json) std::cout << json{{"instances", out}}.dump() << "\n";
        return failures == 0 ? 0 : 1;
      };
    });
  }
  // recognize [--top-k K] FILE...
  {
    auto c = std::make_shared<Connection>();
    auto top_k = std::make_shared<std::optional<int>>();
    auto files = std::make_shared<std::vector<std::string>>();
    CLI::App* cmd = app.add_subcommand("recognize", "Recognize views");
    AddConnectionOptions(*cmd, *c);
    cmd->add_option("--top-k", *top_k, TopKHelp("neighbours to return"));
    cmd->add_option("files", *files, ".pcd or .ply files")->required();
    cmd->callback([=, &run] {
      run = [=] {
        client::MemoryClient client = Connect(*c);
        json out = json::array();
        int failures = 0;
        for (const std::string& file : *files) {
          absl::StatusOr<PointCloud> cloud = Load(file);
          absl::StatusOr<v1::RecognizeResponse> r =
              cloud.ok() ? client.Recognize(*cloud, *top_k) : cloud.status();
          if (!r.ok()) {
            failures += Fail("recognize", r.status(), file);
            continue;
          }
          if (c->json) {
            out.push_back({{"file", file},
                           {"known", r->known()},
                           {"label", r->label()},
                           {"distance", JsonFloat(r->distance())},
                           {"recognition_id", r->recognition_id()},
                           {"neighbours", NeighboursJson(*r)}});
          } else {
            std::cout << file << "\t" << (r->known() ? r->label() : "unknown")
                      << "\t" << FloatText(r->distance()) << "\t"
                      << r->recognition_id() << "\n";
          }
        }
        if (c->json) std::cout << json{{"results", out}}.dump() << "\n";
        return failures == 0 ? 0 : 1;
      };
    });
  }
  // recognize-scene [--top-k K] [--points] [scene flags] FILE...
  {
    auto c = std::make_shared<Connection>();
    auto top_k = std::make_shared<std::optional<int>>();
    auto points = std::make_shared<bool>(false);
    auto files = std::make_shared<std::vector<std::string>>();
    CLI::App* cmd = app.add_subcommand(
        "recognize-scene",
        "Find the table in whole frames and recognize every object on it");
    AddConnectionOptions(*cmd, *c);
    cmd->add_option("--top-k", *top_k, TopKHelp("neighbours per object"));
    cmd->add_flag("--points", *points,
                  "also print each object's point indices into the file");
    // Only the flags given are sent; the others take the server's defaults.
    // The flags write into it while parsing: the callback, which lives as
    // long as the command, keeps it.
    auto scene_flags = std::make_shared<SceneFlags>(*cmd, SceneOptions{});
    cmd->add_option("files", *files, ".pcd or .ply frames")->required();
    cmd->callback([=, &run] {
      run = [=] {
        // Only the flags given go to the wire; the others are the server's.
        const v1::SceneOptions options = SceneOptionsToProto(
            scene_flags->Parsed(),
            [&](std::string_view name) { return scene_flags->Given(name); });
        client::MemoryClient client = Connect(*c);
        json out = json::array();
        int failures = 0;
        for (const std::string& file : *files) {
          absl::StatusOr<SceneCloud> scene = LoadSceneFile(file);
          absl::StatusOr<v1::RecognizeSceneResponse> r =
              scene.ok()
                  ? client.RecognizeScene(*scene, options, *top_k, *points)
                  : scene.status();
          if (!r.ok()) {
            failures += Fail("recognize-scene", r.status(), file);
            continue;
          }
          if (c->json) {
            // The HTTP API's JSON (http/json_mapping.h).
            json result = http::SceneToJson(*r);
            result["file"] = file;
            out.push_back(std::move(result));
            continue;
          }
          PrintScene(file, *r, *points);
        }
        if (c->json) std::cout << json{{"scenes", out}}.dump() << "\n";
        return failures == 0 ? 0 : 1;
      };
    });
  }
  // correct --label NAME (--recognition-id ID | --session S --track-id T
  //         [--views K] [--session-robot R] | FILE)
  {
    auto c = std::make_shared<Connection>();
    auto label = std::make_shared<std::string>();
    auto recognition_id = std::make_shared<std::string>();
    auto session = std::make_shared<std::string>();
    auto track_id = std::make_shared<int64_t>(0);
    auto views = std::make_shared<std::optional<int>>();
    auto owner = std::make_shared<std::string>();
    auto file = std::make_shared<std::string>();
    CLI::App* cmd = app.add_subcommand(
        "correct",
        "Store a mistaken view (or a tracked object's views) "
        "under its true label");
    AddConnectionOptions(*cmd, *c);
    cmd->add_option("--label", *label, "the true category")->required();
    CLI::Option* by_id = cmd->add_option("--recognition-id", *recognition_id,
                                         "from a recent recognize");
    CLI::Option* by_session = cmd->add_option(
        "--session", *session, "with --track-id: a tracking session's track");
    CLI::Option* by_track =
        cmd->add_option("--track-id", *track_id, "the track to teach");
    CLI::Option* count = cmd->add_option(
        "--views", *views,
        absl::StrCat("with --track-id: views to store (1 to ",
                     kMaxTrackViewsTaught,
                     "; unset: ", kDefaultTrackViewsTaught, ")"));
    CLI::Option* whose = cmd->add_option(
        "--session-robot", *owner,
        "with --track-id: the robot whose session it is (default: this one)");
    CLI::Option* by_file = cmd->add_option("file", *file, "or the view itself");
    by_session->needs(by_track);
    by_track->needs(by_session);
    count->needs(by_track);
    whose->needs(by_track);
    by_id->excludes(by_file)->excludes(by_track);
    by_track->excludes(by_file);
    cmd->callback([=, &run] {
      run = [=]() -> int {
        if (recognition_id->empty() && session->empty() && file->empty()) {
          std::cerr << "objmem correct: give --recognition-id, --session with "
                       "--track-id, or a FILE\n";
          return 2;
        }
        client::MemoryClient client = Connect(*c);
        const auto one = [](absl::StatusOr<int64_t> id)
            -> absl::StatusOr<std::vector<int64_t>> {
          if (!id.ok()) return id.status();
          return std::vector<int64_t>{*id};
        };
        absl::StatusOr<std::vector<int64_t>> ids;
        if (!recognition_id->empty()) {
          absl::StatusOr<int64_t> id =
              client.CorrectById(*label, *recognition_id);
          ids = one(id);
        } else if (!session->empty()) {
          absl::StatusOr<v1::CorrectResponse> taught =
              client.CorrectTrack(*label, *session, *track_id, *views, *owner);
          ids = taught.ok()
                    ? absl::StatusOr<std::vector<int64_t>>(
                          std::vector<int64_t>(taught->instance_ids().begin(),
                                               taught->instance_ids().end()))
                    : taught.status();
        } else {
          absl::StatusOr<PointCloud> cloud = Load(*file);
          absl::StatusOr<int64_t> id =
              cloud.ok() ? client.CorrectWithCloud(*label, *cloud)
                         : cloud.status();
          ids = one(id);
        }
        if (!ids.ok()) return Fail("correct", ids.status());
        if (c->json) {
          std::cout << json{{"instance_id", ids->front()},
                            {"instance_ids", *ids},
                            {"memory_version", client.memory_version()}}
                           .dump()
                    << "\n";
        } else {
          for (int64_t id : *ids) std::cout << id << "\n";
        }
        return 0;
      };
    });
  }
  // categories
  {
    auto c = std::make_shared<Connection>();
    CLI::App* cmd =
        app.add_subcommand("categories", "List the known categories");
    AddConnectionOptions(*cmd, *c);
    cmd->callback([=, &run] {
      run = [=] {
        client::MemoryClient client = Connect(*c);
        absl::StatusOr<v1::ListCategoriesResponse> r = client.ListCategories();
        if (!r.ok()) return Fail("categories", r.status());
        json out = json::array();
        for (const v1::Category& category : r->categories()) {
          if (c->json) {
            out.push_back({{"name", category.name()},
                           {"instance_count", category.instance_count()}});
          } else {
            std::cout << category.name() << "\t" << category.instance_count()
                      << "\n";
          }
        }
        if (c->json) std::cout << json{{"categories", out}}.dump() << "\n";
        return 0;
      };
    });
  }
  // instances [--category NAME] [--taught-by ROBOT] [--limit N]
  {
    auto c = std::make_shared<Connection>();
    auto request = std::make_shared<v1::ListInstancesRequest>();
    auto category = std::make_shared<std::string>();
    auto taught_by = std::make_shared<std::string>();
    auto limit = std::make_shared<int64_t>(0);
    CLI::App* cmd = app.add_subcommand("instances", "List stored instances");
    AddConnectionOptions(*cmd, *c);
    cmd->add_option("--category", *category, "only this category");
    cmd->add_option("--taught-by", *taught_by,
                    "only instances from this robot");
    cmd->add_option("--limit", *limit, "at most this many (0: all)");
    cmd->callback([=, &run] {
      run = [=] {
        client::MemoryClient client = Connect(*c);
        v1::ListInstancesRequest page;
        page.set_category(*category);
        page.set_robot_id(*taught_by);
        page.set_page_size(1000);
        json out = json::array();
        int64_t listed = 0;
        while (true) {
          absl::StatusOr<v1::ListInstancesResponse> r =
              client.ListInstances(page);
          if (!r.ok()) return Fail("instances", r.status());
          for (const v1::Instance& i : r->instances()) {
            if (*limit > 0 && listed >= *limit) break;
            ++listed;
            if (c->json) {
              out.push_back(http::InstanceToJson(i));
            } else {
              // A track's view ends with where it was seen.
              std::cout << i.instance_id() << "\t" << i.label() << "\t"
                        << i.robot_id() << "\t"
                        << http::LearningEventName(i.event()) << "\t"
                        << i.point_count() << "\t"
                        << (i.has_track()
                                ? absl::StrFormat(
                                      "%s/%s#%d@%.6f", i.track().robot_id(),
                                      i.track().session(), i.track().track_id(),
                                      i.track().stamp())
                                : "-")
                        << "\n";
            }
          }
          if (r->next_page_token().empty() || (*limit > 0 && listed >= *limit))
            break;
          page.set_page_token(r->next_page_token());
        }
        if (c->json) std::cout << json{{"instances", out}}.dump() << "\n";
        return 0;
      };
    });
  }
  // delete ID...
  {
    auto c = std::make_shared<Connection>();
    auto ids = std::make_shared<std::vector<int64_t>>();
    CLI::App* cmd = app.add_subcommand("delete", "Delete instances by id");
    AddConnectionOptions(*cmd, *c);
    cmd->add_option("ids", *ids, "instance ids")->required();
    cmd->callback([=, &run] {
      run = [=] {
        client::MemoryClient client = Connect(*c);
        int failures = 0;
        json deleted = json::array();
        for (int64_t id : *ids) {
          absl::Status status = client.DeleteInstance(id);
          if (!status.ok()) {
            failures += Fail("delete", status);
          } else {
            deleted.push_back(id);
          }
        }
        if (c->json) {
          std::cout << json{{"deleted", deleted},
                            {"memory_version", client.memory_version()}}
                           .dump()
                    << "\n";
        }
        return failures == 0 ? 0 : 1;
      };
    });
  }
  // forget NAME
  {
    auto c = std::make_shared<Connection>();
    auto name = std::make_shared<std::string>();
    CLI::App* cmd = app.add_subcommand("forget", "Forget a whole category");
    AddConnectionOptions(*cmd, *c);
    cmd->add_option("name", *name, "the category")->required();
    cmd->callback([=, &run] {
      run = [=] {
        client::MemoryClient client = Connect(*c);
        absl::StatusOr<int64_t> count = client.ForgetCategory(*name);
        if (!count.ok()) return Fail("forget", count.status());
        if (c->json) {
          std::cout << json{{"deleted_count", *count},
                            {"memory_version", client.memory_version()}}
                           .dump()
                    << "\n";
        } else {
          std::cout << *count << "\n";
        }
        return 0;
      };
    });
  }
  // backup DEST
  {
    auto c = std::make_shared<Connection>();
    auto destination = std::make_shared<std::string>();
    CLI::App* cmd = app.add_subcommand(
        "backup",
        "Copy the server's database to DEST while robots keep teaching");
    AddConnectionOptions(*cmd, *c);
    cmd->add_option("destination", *destination,
                    "a new file on the server's machine (a relative path is "
                    "taken from this directory: for a local server)")
        ->required();
    cmd->callback([=, &run] {
      run = [=] {
        client::MemoryClient client = Connect(*c);
        absl::StatusOr<v1::BackupResponse> backup = client.Backup(
            std::filesystem::absolute(*destination).lexically_normal());
        if (!backup.ok()) return Fail("backup", backup.status());
        if (c->json) {
          std::cout << json{{"instance_count", backup->instance_count()},
                            {"bytes", backup->bytes()}}
                           .dump()
                    << "\n";
        } else {
          std::cout << "backed up " << backup->instance_count()
                    << " instances (" << backup->bytes() << " bytes) to "
                    << *destination << "\n";
        }
        return 0;
      };
    });
  }
  // info: waits until the server serves (up to --timeout), then prints.
  {
    auto c = std::make_shared<Connection>();
    CLI::App* cmd = app.add_subcommand(
        "info", "Wait until the server serves, then print its configuration");
    AddConnectionOptions(*cmd, *c);
    cmd->callback([=, &run] {
      run = [=] {
        client::MemoryClient client = Connect(*c);
        absl::Status serving =
            client.WaitUntilServing(std::chrono::milliseconds(
                static_cast<int64_t>(c->timeout_seconds * 1000)));
        if (!serving.ok()) return Fail("info", serving);
        absl::StatusOr<v1::GetMemoryInfoResponse> r = client.GetMemoryInfo();
        if (!r.ok()) return Fail("info", r.status());
        const v1::MemoryConfig& config = r->config();
        json out = {{"server_version", r->server_version()},
                    {"instance_count", r->instance_count()},
                    {"category_count", r->category_count()},
                    {"descriptor", config.shape_descriptor()},
                    {"bins", config.bins()},
                    {"sign_mode", config.sign_mode()},
                    {"color_space", config.color_space()},
                    {"color_model", config.color_model()},
                    {"color_bins", config.color_bins()},
                    {"color_weight", JsonFloat(config.color_weight())},
                    {"distance", config.distance()},
                    {"descriptor_size", r->descriptor_size()},
                    {"max_points", r->max_points()},
                    {"recognition_cache_size", r->recognition_cache_size()},
                    {"recognition_cache_ttl_seconds",
                     r->recognition_cache_ttl_seconds()},
                    {"memory_version", r->memory_version()},
                    {"log_head", r->log_head()},
                    {"replica_id", r->replica_id()},
                    {"storage", r->storage()},
                    {"auth", r->auth()},
                    {"token_count", r->token_count()}};
        if (config.has_unknown_threshold()) {
          out["unknown_threshold"] = JsonFloat(config.unknown_threshold());
        }
        if (c->json) {
          std::cout << out.dump() << "\n";
        } else {
          for (const auto& [key, value] : out.items()) {
            std::cout << key << "\t"
                      << (value.is_string() ? value.get<std::string>()
                                            : value.dump())
                      << "\n";
          }
        }
        return 0;
      };
    });
  }
  // import DIR: one subfolder per category.
  {
    auto c = std::make_shared<Connection>();
    auto dir = std::make_shared<std::string>();
    auto parallel = std::make_shared<int>(8);
    CLI::App* cmd = app.add_subcommand(
        "import", "Teach a dataset folder (one subfolder per category)");
    AddConnectionOptions(*cmd, *c);
    cmd->add_option("--parallel", *parallel, "teaches in flight (1..64)")
        ->capture_default_str()
        ->check(CLI::Range(1, 64));
    cmd->add_option("dir", *dir, "dataset folder")->required();
    cmd->callback([=, &run] {
      run = [=]() -> int {
        namespace fs = std::filesystem;
        std::vector<std::pair<std::string, std::string>> work;  // label, file
        std::error_code error;
        for (const fs::directory_entry& category :
             fs::directory_iterator(*dir, error)) {
          if (!category.is_directory()) continue;
          for (const fs::directory_entry& file :
               fs::directory_iterator(category.path(), error)) {
            const std::string extension = file.path().extension().string();
            if (file.is_regular_file() &&
                (extension == ".pcd" || extension == ".ply")) {
              work.emplace_back(category.path().filename().string(),
                                file.path().string());
            }
          }
        }
        if (error) {
          std::cerr << "objmem import: " << *dir << ": " << error.message()
                    << "\n";
          return 1;
        }
        std::sort(work.begin(), work.end());
        client::MemoryClient client = Connect(*c);
        std::mutex mutex;  // guards done, failed and the output
        size_t done = 0, failed = 0;
        const bool tty = isatty(STDERR_FILENO) != 0;
        const auto start = std::chrono::steady_clock::now();
        // The calls wait on the network, not the cores: --parallel of them
        // in flight at once.
        WorkerPool pool(static_cast<size_t>(*parallel - 1));
        pool.ParallelFor(work.size(), [&](size_t i) {
          absl::StatusOr<PointCloud> cloud = Load(work[i].second);
          absl::StatusOr<int64_t> id =
              cloud.ok() ? client.Teach(work[i].first, *cloud) : cloud.status();
          std::lock_guard lock(mutex);
          if (!id.ok()) {
            ++failed;
            Fail("import", id.status(), work[i].second);
          }
          const size_t finished = ++done;
          if (tty || finished == work.size()) {
            const int width = 30;
            const int filled = static_cast<int>(
                width * finished / std::max<size_t>(work.size(), 1));
            std::fprintf(stderr, "\r[%s%s] %zu/%zu",
                         std::string(filled, '#').c_str(),
                         std::string(width - filled, ' ').c_str(), finished,
                         work.size());
            if (finished == work.size()) std::fprintf(stderr, "\n");
          }
        });
        const double seconds = std::chrono::duration<double>(
                                   std::chrono::steady_clock::now() - start)
                                   .count();
        std::set<std::string> categories;
        for (const auto& [label, file] : work) categories.insert(label);
        const size_t imported = work.size() - failed;
        const double rate = seconds > 0 ? imported / seconds : 0;
        if (c->json) {
          std::cout << json{{"imported", imported},
                            {"failed", failed},
                            {"memory_version", client.memory_version()},
                            {"categories", categories.size()},
                            {"seconds", seconds},
                            {"instances_per_second", rate}}
                           .dump()
                    << "\n";
        } else {
          std::printf(
              "imported %zu views in %zu categories in %.2f s (%.0f "
              "instances/s), %zu failed\n",
              imported, categories.size(), seconds, rate, failed);
        }
        return failed == 0 ? 0 : 1;
      };
    });
  }
}

}  // namespace objmem::cli
