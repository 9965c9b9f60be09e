#include "objmem/tracking_options_proto.h"

#include <string>

namespace objmem {

TrackerOptions TrackerOptionsFromProto(const v1::TrackingOptions& proto,
                                       const TrackerOptions& defaults) {
  TrackerOptions options = defaults;
  const google::protobuf::Descriptor& wire = *proto.GetDescriptor();
  const google::protobuf::Reflection& reflection = *proto.GetReflection();
  for (const TrackerOptionField& field : TrackerOptionFields()) {
    const google::protobuf::FieldDescriptor& from =
        *wire.FindFieldByName(std::string(field.name));
    if (!reflection.HasField(proto, &from)) continue;
    if (field.real != nullptr) {
      options.*field.real = reflection.GetDouble(proto, &from);
    } else {
      options.*field.count = reflection.GetInt32(proto, &from);
    }
  }
  return options;
}

v1::TrackingOptions TrackerOptionsToProto(
    const TrackerOptions& options,
    const std::function<bool(std::string_view)>& given) {
  v1::TrackingOptions proto;
  const google::protobuf::Descriptor& wire = *proto.GetDescriptor();
  const google::protobuf::Reflection& reflection = *proto.GetReflection();
  for (const TrackerOptionField& field : TrackerOptionFields()) {
    if (given && !given(field.name)) continue;
    const google::protobuf::FieldDescriptor& to =
        *wire.FindFieldByName(std::string(field.name));
    if (field.real != nullptr) {
      reflection.SetDouble(&proto, &to, options.*field.real);
    } else {
      reflection.SetInt32(&proto, &to, options.*field.count);
    }
  }
  return proto;
}

}  // namespace objmem
