#ifndef OBJMEM_CLI_PLOT_SCRIPT_H_
#define OBJMEM_CLI_PLOT_SCRIPT_H_

#include <string>
#include <vector>

namespace objmem::cli {

// Runs plot_results.py (client/python/; share/objmem/ beside the objmem
// binary's bin/, installed or in the build) with Debian's python3 and
// matplotlib: `arguments`, then
// --out `dir`. Arguments go to the program as they are, never through a
// shell. The script's output goes to stderr (stdout is the command's).
// Returns its exit code, or 1 when it cannot be started.
int RunPlotScript(const std::vector<std::string>& arguments,
                  const std::string& dir);

}  // namespace objmem::cli

#endif  // OBJMEM_CLI_PLOT_SCRIPT_H_
