#include "testing/cli.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "testing/testing.hpp"

namespace galileo::testing {

CliRun RunGalileo(const std::string& args, const std::string& env, const std::string& executable) {
  const std::string exe = executable.empty() ? GalileoExecutable() : executable;
  const std::string cmd = env + " " + exe + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return {-1, "popen failed: " + cmd};
  std::string out;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

int StoppedExitCode(const std::vector<std::string>& args, const std::string& marker, int count,
                    int sig) {
  int pipefd[2];
  if (pipe(pipefd) != 0) return -1;
  const std::string exe = GalileoExecutable();
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(pipefd[1], 1);
    close(pipefd[0]);
    std::vector<char*> argv{const_cast<char*>("galileo")};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  close(pipefd[1]);
  FILE* child = fdopen(pipefd[0], "r");
  std::string seen;
  int found = 0;
  for (int ch; found < count && (ch = fgetc(child)) != EOF;) {
    seen += static_cast<char>(ch);
    if (seen.size() >= marker.size() &&
        seen.compare(seen.size() - marker.size(), marker.size(), marker) == 0)
      ++found;
  }
  if (sig != SIGPIPE) {
    kill(pid, sig);
    while (fgetc(child) != EOF) {
    }
  }
  fclose(child);
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void ScratchTest::SetUp() {
  dir_ = std::filesystem::temp_directory_path() /
         (prefix_ + std::to_string(::getpid()) + "_" +
          ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::create_directories(dir_);
}

void ScratchTest::TearDown() { std::filesystem::remove_all(dir_); }

std::string ScratchTest::write(const std::string& name, const std::string& text) {
  const std::filesystem::path p = dir_ / name;
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p) << text;
  return p.string();
}

}  // namespace galileo::testing
