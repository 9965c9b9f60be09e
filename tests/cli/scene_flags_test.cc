// SceneFlags: one flag per SceneOptionFields entry, parsed by CLI11 as the
// programs parse them, with errors that name the flag.
#include "cli/scene_flags.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace objmem::cli {
namespace {

struct Parsed {
  CLI::App app{"test"};
  SceneFlags flags;
  explicit Parsed(std::vector<std::string> words) : flags(app, SceneOptions{}) {
    std::vector<const char*> argv = {"test"};
    for (const std::string& w : words) argv.push_back(w.c_str());
    app.parse(static_cast<int>(argv.size()), argv.data());
  }
};

TEST(SceneFlagsTest, EveryFieldHasItsFlag) {
  Parsed parsed({});
  for (const SceneOptionField& field : SceneOptionFields()) {
    EXPECT_NE(parsed.app.get_option_no_throw(SceneFlags::FlagOf(field.name)),
              nullptr)
        << field.name;
    EXPECT_FALSE(parsed.flags.Given(field.name)) << field.name;
  }
  EXPECT_EQ(*parsed.flags.Options(), SceneOptions{});
}

TEST(SceneFlagsTest, FlagsReachTheirFieldsAndSayWhichWereGiven) {
  Parsed parsed({"--up", "0,-1,0", "--cluster-tolerance", "0.03",
                 "--max-objects", "5", "--table-aligned-frame"});
  absl::StatusOr<SceneOptions> options = parsed.flags.Options();
  ASSERT_TRUE(options.ok()) << options.status();
  ASSERT_TRUE(options->up.has_value());
  EXPECT_EQ((*options->up)[1], -1.0f);
  EXPECT_EQ(options->cluster_tolerance, 0.03);
  EXPECT_EQ(options->max_objects, 5);
  EXPECT_TRUE(options->table_aligned_frame);
  EXPECT_EQ(options->voxel_size, SceneOptions{}.voxel_size);
  EXPECT_TRUE(parsed.flags.Given("up"));
  EXPECT_TRUE(parsed.flags.Given("max_objects"));
  EXPECT_FALSE(parsed.flags.Given("voxel_size"));
}

// The validator's errors name the flag, for a field's own limit and for a
// limit between fields alike.
TEST(SceneFlagsTest, RefusalsNameTheFlagAndTheLimit) {
  const struct {
    std::vector<std::string> words;
    std::string message;
  } cases[] = {
      {{"--cluster-tolerance", "-1"},
       "--cluster-tolerance is -1; it must be a finite value > 0 (metres)"},
      {{"--max-objects", "0"}, "--max-objects is 0; it must be in [1, 256]"},
      {{"--min-height-cap", "0.3", "--max-height", "0.2"},
       "--min-height-cap is 0.3; it must be below --max-height (0.2)"},
      {{"--min-height", "0.02"},
       "--min-height is 0.02; it must be at most --min-height-cap (0.01)"},
      {{"--voxel-size", "0.05"},
       "--voxel-size is 0.05; it must be at most --cluster-tolerance (0.02)"},
      {{"--up", "0,0,0"}, "--up is (0, 0, 0)"},
  };
  for (const auto& c : cases) {
    Parsed parsed(c.words);
    absl::StatusOr<SceneOptions> options = parsed.flags.Options();
    ASSERT_FALSE(options.ok()) << c.message;
    EXPECT_EQ(options.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(options.status().message().find(c.message), std::string::npos)
        << options.status();
  }
}

}  // namespace
}  // namespace objmem::cli
