// `galileo plot DIR`: finds the plot script and an interpreter that has matplotlib.
#include "plot_command.hpp"

#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <vector>

#include "galileo/core/error.hpp"
#include "share_dir.hpp"

extern char** environ;

namespace galileo::app {
namespace {

namespace fs = std::filesystem;

constexpr int kNoMatplotlib = 3;  // the script's exit code when matplotlib does not import
constexpr int kNotFound = -1;

// Runs argv[0] (looked up on PATH) and waits: its exit code, or kNotFound.
int run_program(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int err = posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), environ);
  if (err == ENOENT || err == EACCES) return kNotFound;
  if (err != 0) throw Error("cannot start '" + args[0] + "': " + std::strerror(err));
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR)
      throw Error("waiting for '" + args[0] + "' failed: " + std::strerror(errno));
  if (WIFSIGNALED(status))
    throw Error("'" + args[0] + "' was killed by signal " + std::to_string(WTERMSIG(status)));
  return WEXITSTATUS(status);
}

// GALILEO_PYTHON if set; else python3 on PATH, then Debian's own interpreter, where the
// python3-matplotlib package installs (a PATH python3 may be another build without it).
std::vector<std::string> interpreters() {
  if (const char* p = std::getenv("GALILEO_PYTHON"); p != nullptr && *p != '\0') return {p};
  std::vector<std::string> out = {"python3"};
  const std::string debian = "/usr/bin/python3";
  if (fs::exists(debian)) out.push_back(debian);
  return out;
}

}  // namespace

int run_plot(const PlotArgs& a) {
  if (!fs::is_directory(a.dir)) throw Error("run folder '" + a.dir + "' does not exist");
  if (!fs::exists(fs::path(a.dir) / "trajectory.csv") && !fs::exists(fs::path(a.dir) / "log.csv") &&
      !fs::exists(fs::path(a.dir) / "results.json"))
    throw Error("'" + a.dir +
                "' holds no known outputs: expected trajectory.csv (galileo solve --out), "
                "log.csv (galileo mpc --out) or results.json (galileo batch --out)");
  const fs::path script = share_dir() / "plot" / "galileo_plot.py";
  if (!fs::exists(script))
    throw Error("the plot script '" + script.string() + "' is missing: reinstall galileo");
  // The script stays quiet when matplotlib is missing: the message below names every try.
  ::setenv("GALILEO_PLOT_QUIET_PROBE", "1", 1);
  std::string tried;
  for (const std::string& python : interpreters()) {
    std::vector<std::string> args = {python, script.string(), a.dir, "--format", a.format};
    if (!a.out.empty()) args.insert(args.end(), {"--out", a.out});
    const int rc = run_program(args);
    tried += (tried.empty() ? "" : ", ") + python +
             (rc == kNotFound ? " (not found)" : " (no matplotlib)");
    if (rc == kNotFound || rc == kNoMatplotlib) continue;
    if (rc == 0 || rc == 2) return rc;  // 2: the script said what is wrong
    throw Error("the plot script failed (exit code " + std::to_string(rc) + ") on '" + a.dir + "'");
  }
  throw Error("no python3 with matplotlib to plot with (tried " + tried +
              "): install Debian's python3-matplotlib (scripts/setup does), or set GALILEO_PYTHON");
}

}  // namespace galileo::app
