#ifndef OBJMEM_PROTO_OBJMEM_SCENE_OPTIONS_PROTO_H_
#define OBJMEM_PROTO_OBJMEM_SCENE_OPTIONS_PROTO_H_

// SceneOptions on the wire (objmem.v1.SceneOptions), field for field by the
// names of SceneOptionFields, so that a field added to the table is mapped
// with nothing written here. The server reads requests with it; the robot's
// CLI writes them. Plain functions of their arguments.

#include <functional>
#include <string_view>

#include "objmem/v1/perceptual_memory.pb.h"
#include "scene/scene_options.h"

namespace objmem {

// A request's options over `defaults`: the fields it leaves unset keep
// them. Unchecked (ValidateSceneOptions is the caller's).
SceneOptions SceneOptionsFromProto(const v1::SceneOptions& proto,
                                   const SceneOptions& defaults);

// The fields of `options` that `given` names (every field when it is
// empty; `up` only when set) as the wire's; the others left unset.
v1::SceneOptions SceneOptionsToProto(
    const SceneOptions& options,
    const std::function<bool(std::string_view)>& given = {});

}  // namespace objmem

#endif  // OBJMEM_PROTO_OBJMEM_SCENE_OPTIONS_PROTO_H_
