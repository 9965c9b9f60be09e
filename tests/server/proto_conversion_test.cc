// The wire's SceneOptions and the scene room's, mapped through the one
// table of the options (SceneOptionFields); and TrackingOptions and the
// tracker's, through theirs (TrackerOptionFields).
#include "server/proto_conversion.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "objmem/tracking_options_proto.h"

namespace objmem::server {
namespace {

using google::protobuf::FieldDescriptor;

// Every option is a wire field of the same name and type, and every wire
// field an option: a field added to one side only fails here.
TEST(ProtoConversionTest, TheOptionsTableIsTheWiresFields) {
  const google::protobuf::Descriptor& wire = *v1::SceneOptions::descriptor();
  std::set<std::string> named;
  for (const SceneOptionField& field : SceneOptionFields()) {
    SCOPED_TRACE(std::string(field.name));
    named.insert(std::string(field.name));
    const FieldDescriptor* to = wire.FindFieldByName(std::string(field.name));
    ASSERT_NE(to, nullptr);
    switch (field.kind) {
      case SceneOptionField::Kind::kVector:
        EXPECT_EQ(to->cpp_type(), FieldDescriptor::CPPTYPE_MESSAGE);
        break;
      case SceneOptionField::Kind::kReal:
        EXPECT_EQ(to->cpp_type(), FieldDescriptor::CPPTYPE_DOUBLE);
        EXPECT_NE(field.real, nullptr);
        break;
      case SceneOptionField::Kind::kCount:
        EXPECT_EQ(to->cpp_type(), FieldDescriptor::CPPTYPE_INT32);
        EXPECT_NE(field.count, nullptr);
        break;
      case SceneOptionField::Kind::kSwitch:
        EXPECT_EQ(to->cpp_type(), FieldDescriptor::CPPTYPE_BOOL);
        EXPECT_NE(field.on, nullptr);
        break;
    }
  }
  EXPECT_EQ(named.size(), static_cast<size_t>(wire.field_count()));
}

TEST(ProtoConversionTest, SceneOptionsRoundTripAndUnsetFieldsTakeTheDefaults) {
  SceneOptions options;
  options.up = std::array<float, 3>{0, -1, 0.5f};
  options.plane_distance = 0.015;
  options.min_plane_points = 4000;
  options.max_plane_tilt_degrees = 10;
  options.min_height = 0.005;
  options.min_height_sigmas = 2.5;
  options.min_height_cap = 0.02;
  options.max_height = 0.4;
  options.cluster_tolerance = 0.03;
  options.min_object_voxels = 20;
  options.max_object_voxels = 9000;
  options.max_range = 3;
  options.max_objects = 7;
  options.voxel_size = 0.008;
  options.table_aligned_frame = true;
  options.split_touching = !SceneOptions{}.split_touching;
  EXPECT_EQ(SceneOptionsFromProto(SceneOptionsToProto(options), {}), options);
  // Unset wire fields take the defaults given (the server's flags).
  SceneOptions defaults;
  defaults.max_objects = 3;
  v1::SceneOptions only;
  only.set_cluster_tolerance(0.05);
  SceneOptions expected = defaults;
  expected.cluster_tolerance = 0.05;
  EXPECT_EQ(SceneOptionsFromProto(only, defaults), expected);
}

// The tracker's table and the wire's TrackingOptions name the same fields,
// of the same types: a field added to one side only fails here.
TEST(ProtoConversionTest, TheTrackerOptionsTableIsTheWiresFields) {
  const google::protobuf::Descriptor& wire = *v1::TrackingOptions::descriptor();
  std::set<std::string> named;
  for (const TrackerOptionField& field : TrackerOptionFields()) {
    SCOPED_TRACE(std::string(field.name));
    named.insert(std::string(field.name));
    const FieldDescriptor* to = wire.FindFieldByName(std::string(field.name));
    ASSERT_NE(to, nullptr);
    EXPECT_EQ(to->cpp_type(), field.real != nullptr
                                  ? FieldDescriptor::CPPTYPE_DOUBLE
                                  : FieldDescriptor::CPPTYPE_INT32);
    EXPECT_NE((field.real != nullptr) + (field.count != nullptr), 0);
  }
  EXPECT_EQ(named.size(), static_cast<size_t>(wire.field_count()));
}

TEST(ProtoConversionTest,
     TrackerOptionsRoundTripAndUnsetFieldsTakeTheDefaults) {
  TrackerOptions options;
  for (const TrackerOptionField& field : TrackerOptionFields()) {
    // Every field off its default, within its limits.
    if (field.real != nullptr) {
      options.*field.real = field.low_open ? field.low + 0.5 : field.low;
    } else {
      options.*field.count = static_cast<int>(field.low) + 1;
    }
  }
  ASSERT_TRUE(ValidateTrackerOptions(options).ok())
      << ValidateTrackerOptions(options);
  ASSERT_NE(options, TrackerOptions{});
  EXPECT_EQ(TrackerOptionsFromProto(TrackerOptionsToProto(options), {}),
            options);
  // Only the fields given travel; the rest are the defaults'.
  TrackerOptions defaults;
  defaults.confirm_frames = 7;
  const v1::TrackingOptions fusion = TrackerOptionsToProto(
      options,
      [](std::string_view name) { return name == "fusion_neighbours"; });
  const TrackerOptions mixed = TrackerOptionsFromProto(fusion, defaults);
  EXPECT_EQ(mixed.fusion_neighbours, options.fusion_neighbours);
  EXPECT_EQ(mixed.confirm_frames, 7);
  EXPECT_EQ(mixed.max_tracks, defaults.max_tracks);
}

}  // namespace
}  // namespace objmem::server
