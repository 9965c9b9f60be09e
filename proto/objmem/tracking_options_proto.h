#ifndef OBJMEM_PROTO_OBJMEM_TRACKING_OPTIONS_PROTO_H_
#define OBJMEM_PROTO_OBJMEM_TRACKING_OPTIONS_PROTO_H_

// TrackerOptions on the wire (objmem.v1.TrackingOptions), field for field
// by the names of TrackerOptionFields, as SceneOptions' mapping is. Plain
// functions of their arguments.

#include <functional>
#include <string_view>

#include "objmem/v1/perceptual_memory.pb.h"
#include "tracking/tracker_options.h"

namespace objmem {

// A request's options over `defaults`: the fields it leaves unset keep
// them. Unchecked (ValidateTrackerOptions is the caller's).
TrackerOptions TrackerOptionsFromProto(const v1::TrackingOptions& proto,
                                       const TrackerOptions& defaults);

// The fields of `options` that `given` names (every field when it is
// empty) as the wire's; the others left unset.
v1::TrackingOptions TrackerOptionsToProto(
    const TrackerOptions& options,
    const std::function<bool(std::string_view)>& given = {});

}  // namespace objmem

#endif  // OBJMEM_PROTO_OBJMEM_TRACKING_OPTIONS_PROTO_H_
