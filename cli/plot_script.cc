#include "cli/plot_script.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

extern char** environ;

namespace objmem::cli {

int RunPlotScript(const std::vector<std::string>& arguments,
                  const std::string& dir) {
  std::error_code error;
  const std::filesystem::path self =
      std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) return 1;
  // Installed as PREFIX/bin/objmem and PREFIX/share/objmem/plot_results.py;
  // the build tree keeps the same layout (client/objmem, share/objmem).
  const std::string script =
      (self.parent_path().parent_path() / "share/objmem/plot_results.py")
          .string();
  std::vector<std::string> words = {"/usr/bin/python3", script};
  words.insert(words.end(), arguments.begin(), arguments.end());
  words.push_back("--out");
  words.push_back(dir);
  std::vector<char*> argv;
  for (std::string& word : words) argv.push_back(word.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, STDERR_FILENO, STDOUT_FILENO);
  pid_t pid = 0;
  const int spawned =
      posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) return 1;
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return 1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

}  // namespace objmem::cli
