#ifndef OBJMEM_CLI_PROGRAM_H_
#define OBJMEM_CLI_PROGRAM_H_

#include <CLI/CLI.hpp>
#include <functional>

namespace objmem::cli {

// The end of each program's main: parses the command line into `app`,
// whose verbs set `run`, and runs it. Exit codes: 0 success, 1 a request
// failed (the verb's message on stderr), 2 a usage error (CLI11's).
inline int ParseAndRun(CLI::App& app, std::function<int()>& run, int argc,
                       char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  return run ? run() : 2;
}

}  // namespace objmem::cli

#endif  // OBJMEM_CLI_PROGRAM_H_
