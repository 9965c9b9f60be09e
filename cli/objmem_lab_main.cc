// objmem-lab: the paper's evaluations (offline 10-fold, open-ended with a
// simulated teacher, lighting, scenes) and local descriptions of cloud
// files: the verbs that run the science (GOOD, ESF, VFH, PCL's segmentation)
// in the process. A robot's client is objmem.
//
// Exit codes: ParseAndRun's (cli/program.h).
#include <CLI/CLI.hpp>
#include <functional>

#include "cli/describe_command.h"
#include "cli/evaluate_command.h"
#include "cli/program.h"
#include "recognition/build_info.h"

int main(int argc, char** argv) {
  CLI::App app{
      "objmem-lab: the evaluations and descriptions of objmem (open-ended 3D "
      "object recognition with GOOD + colour)"};
  app.set_version_flag("--version", "objmem-lab " + objmem::BuildDescription());
  app.require_subcommand(1);
  std::function<int()> run;
  objmem::cli::AddDescribeCommand(app, run);
  objmem::cli::AddEvaluateCommand(app, run);
  return objmem::cli::ParseAndRun(app, run, argc, argv);
}
