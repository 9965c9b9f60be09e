#include "objmem/scene_options_proto.h"

#include <string>

namespace objmem {

SceneOptions SceneOptionsFromProto(const v1::SceneOptions& proto,
                                   const SceneOptions& defaults) {
  SceneOptions options = defaults;
  const google::protobuf::Descriptor& wire = *proto.GetDescriptor();
  const google::protobuf::Reflection& reflection = *proto.GetReflection();
  for (const SceneOptionField& field : SceneOptionFields()) {
    const google::protobuf::FieldDescriptor& from =
        *wire.FindFieldByName(std::string(field.name));
    if (!reflection.HasField(proto, &from)) continue;
    switch (field.kind) {
      case SceneOptionField::Kind::kVector:
        options.up = std::array<float, 3>{proto.up().x(), proto.up().y(),
                                          proto.up().z()};
        break;
      case SceneOptionField::Kind::kReal:
        options.*field.real = reflection.GetDouble(proto, &from);
        break;
      case SceneOptionField::Kind::kCount:
        options.*field.count = reflection.GetInt32(proto, &from);
        break;
      case SceneOptionField::Kind::kSwitch:
        options.*field.on = reflection.GetBool(proto, &from);
        break;
    }
  }
  return options;
}

v1::SceneOptions SceneOptionsToProto(
    const SceneOptions& options,
    const std::function<bool(std::string_view)>& given) {
  v1::SceneOptions proto;
  const google::protobuf::Descriptor& wire = *proto.GetDescriptor();
  const google::protobuf::Reflection& reflection = *proto.GetReflection();
  for (const SceneOptionField& field : SceneOptionFields()) {
    if (given && !given(field.name)) continue;
    const google::protobuf::FieldDescriptor& to =
        *wire.FindFieldByName(std::string(field.name));
    switch (field.kind) {
      case SceneOptionField::Kind::kVector:
        if (options.up) {
          proto.mutable_up()->set_x((*options.up)[0]);
          proto.mutable_up()->set_y((*options.up)[1]);
          proto.mutable_up()->set_z((*options.up)[2]);
        }
        break;
      case SceneOptionField::Kind::kReal:
        reflection.SetDouble(&proto, &to, options.*field.real);
        break;
      case SceneOptionField::Kind::kCount:
        reflection.SetInt32(&proto, &to, options.*field.count);
        break;
      case SceneOptionField::Kind::kSwitch:
        reflection.SetBool(&proto, &to, options.*field.on);
        break;
    }
  }
  return proto;
}

}  // namespace objmem
