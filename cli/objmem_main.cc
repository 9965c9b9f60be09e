// objmem: the command-line client of objmem-server, for robots and the
// people who run them: teach, recognize, correct, scenes, imports, the
// memory's administration and the load generator. It links the client
// library, the wire and the cloud-file readers only (no PCL, no SQLite), so
// that it starts fast and installs light; the evaluations and local
// descriptions are objmem-lab's.
//
// Exit codes: ParseAndRun's (cli/program.h).
#include <CLI/CLI.hpp>
#include <functional>

#include "cli/admin_commands.h"
#include "cli/load_command.h"
#include "cli/memory_commands.h"
#include "cli/program.h"
#include "cli/review_commands.h"
#include "cli/track_commands.h"
#include "recognition/build_info.h"

int main(int argc, char** argv) {
  CLI::App app{
      "objmem: the client of objmem-server (open-ended 3D object recognition "
      "with GOOD + colour). The paper's evaluations and local descriptions "
      "are objmem-lab's."};
  app.set_version_flag("--version", "objmem " + objmem::BuildDescription());
  app.require_subcommand(1);
  std::function<int()> run;
  objmem::cli::AddMemoryCommands(app, run);
  objmem::cli::AddTrackCommands(app, run);
  objmem::cli::AddAdminCommands(app, run);
  objmem::cli::AddReviewCommands(app, run);
  objmem::cli::AddLoadCommand(app, run);
  return objmem::cli::ParseAndRun(app, run, argc, argv);
}
