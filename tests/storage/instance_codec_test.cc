// The bytes both stores keep: each decoder's FailedPrecondition for bytes a
// healthy database never holds, naming what is wrong.
#include "storage/instance_codec.h"

#include <gtest/gtest.h>

#include <vector>

namespace objmem::storage {
namespace {

TEST(InstanceCodecTest, DescriptorsRoundTripAndBrokenFloatsAreRefused) {
  const std::vector<float> shape = {0.25f, 0.5f, 0.25f};
  const std::vector<float> color = {120.0f, 0.5f, 0.25f};
  StoredInstance stored;
  stored.id = 7;
  stored.label = "cup";
  stored.robot_id = "arm-1";
  stored.created_unix_micros = 42;
  stored.event = 1;
  stored.shape = AsBytes(std::span<const float>(shape));
  stored.color = AsBytes(std::span<const float>(color));
  absl::StatusOr<Instance> instance = DecodeInstance(stored);
  ASSERT_TRUE(instance.ok()) << instance.status();
  EXPECT_EQ(instance->view.shape, shape);
  EXPECT_EQ(instance->view.color, color);
  EXPECT_EQ(instance->provenance.event, LearningEvent::kCorrect);
  EXPECT_EQ(instance->provenance.robot_id, "arm-1");

  // A descriptor cut short of a whole float: the column is named.
  stored.shape = stored.shape.first(stored.shape.size() - 1);
  const absl::Status cut = DecodeInstance(stored).status();
  EXPECT_EQ(cut.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(cut.message().find("shape has 11 bytes"), std::string::npos) << cut;
  // An event code neither teach nor correct.
  stored.shape = AsBytes(std::span<const float>(shape));
  stored.event = 5;
  EXPECT_EQ(DecodeInstance(stored).status().code(),
            absl::StatusCode::kFailedPrecondition);
}

TEST(InstanceCodecTest, CloudsWithBrokenFloatsAreRefused) {
  const std::vector<float> xyz = {0, 0, 1, 1, 0, 1};
  const std::vector<uint8_t> rgb = {1, 2, 3, 4, 5, 6};
  absl::StatusOr<PointCloud> cloud =
      DecodeCloud(AsBytes(std::span<const float>(xyz)), rgb);
  ASSERT_TRUE(cloud.ok()) << cloud.status();
  EXPECT_EQ(cloud->xyz, xyz);
  EXPECT_EQ(cloud->rgb, rgb);
  const absl::Status broken =
      DecodeCloud(AsBytes(std::span<const float>(xyz)).first(10), rgb).status();
  EXPECT_EQ(broken.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(broken.message().find("corrupt database"), std::string::npos)
      << broken;
}

TEST(InstanceCodecTest, EventAndChangeKindCodesOutsideTheirSetsAreRefused) {
  EXPECT_EQ(*EventFromCode(EventCode(LearningEvent::kTeach)),
            LearningEvent::kTeach);
  EXPECT_EQ(*EventFromCode(EventCode(LearningEvent::kCorrect)),
            LearningEvent::kCorrect);
  for (int64_t code : {-1, 2, 99}) {
    const absl::Status event = EventFromCode(code).status();
    EXPECT_EQ(event.code(), absl::StatusCode::kFailedPrecondition) << code;
    EXPECT_NE(event.message().find(std::to_string(code)), std::string::npos)
        << event;
  }
  for (int64_t code : {0, 1, 2}) {
    EXPECT_EQ(static_cast<int64_t>(*ChangeKindFromCode(code)), code);
  }
  for (int64_t code : {-1, 3, 1000}) {
    const absl::Status kind = ChangeKindFromCode(code).status();
    EXPECT_EQ(kind.code(), absl::StatusCode::kFailedPrecondition) << code;
    EXPECT_NE(kind.message().find(std::to_string(code)), std::string::npos)
        << kind;
  }
}

}  // namespace
}  // namespace objmem::storage
