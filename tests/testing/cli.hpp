#pragma once

// Helpers of the end-to-end tests of the galileo executable: running it, reading what it
// wrote, and a fresh scratch folder per test.

#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <string>
#include <vector>

namespace galileo::testing {

struct CliRun {
  int code;            ///< exit code, -1 if the process did not exit normally
  std::string output;  ///< stdout and stderr together
};

/// Runs `env executable args 2>&1`: env holds VAR=value settings for this run only, and the
/// executable defaults to the built galileo.
CliRun RunGalileo(const std::string& args, const std::string& env = "",
                  const std::string& executable = "");

/// Runs the built galileo with args and stops it once `marker` has appeared `count` times in
/// its standard output: by sending `sig`, or for SIGPIPE by closing the pipe it writes to.
/// Returns its exit code (-1 if it did not exit normally).
int StoppedExitCode(const std::vector<std::string>& args, const std::string& marker, int count,
                    int sig = SIGINT);

/// The whole file as bytes; empty if it cannot be read.
std::string ReadFile(const std::filesystem::path& path);

/// A fixture with a folder of its own per test (under the system's temporary folder, named
/// by prefix, process and test), removed afterwards.
class ScratchTest : public ::testing::Test {
 protected:
  explicit ScratchTest(std::string prefix) : prefix_(std::move(prefix)) {}
  void SetUp() override;
  void TearDown() override;
  /// Writes text to dir_/name (creating its folders) and returns the path.
  std::string write(const std::string& name, const std::string& text);

  std::filesystem::path dir_;

 private:
  std::string prefix_;
};

}  // namespace galileo::testing
