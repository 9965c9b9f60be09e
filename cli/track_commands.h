#ifndef OBJMEM_CLI_TRACK_COMMANDS_H_
#define OBJMEM_CLI_TRACK_COMMANDS_H_

#include <CLI/CLI.hpp>
#include <functional>

namespace objmem::cli {

// The tracking verbs: `objmem track --session NAME [--poses FILE] [--json]
// FRAME...` runs frames through a session in the order given (TrackFrame),
// printing each track as it appears, changes its fused label or ends
// (with --json, one object per frame). Poses come from a TUM RGB-D
// trajectory file (`stamp tx ty tz qx qy qz qw` per line, one per frame in
// order, fixed_frame → camera); without one the camera is fixed and frames
// are --rate Hz apart from now (or --first-stamp). `objmem where [LABEL]
// [--seen-by ROBOT] [--frame F] [--since S] [--until U] [--limit N] [--json]`
// prints where the fleet's tracks last saw objects, newest first
// (FindObjects). Connection options and failures as the memory verbs'.
void AddTrackCommands(CLI::App& app, std::function<int()>& run);

}  // namespace objmem::cli

#endif  // OBJMEM_CLI_TRACK_COMMANDS_H_
