// OutputFolder: a run's folder is replaced whole or not at all.
#include "galileo/core/output.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "galileo/core/error.hpp"
#include "testing/cli.hpp"

namespace galileo {
namespace {

namespace fs = std::filesystem;

class Output : public testing::ScratchTest {
 protected:
  Output() : ScratchTest("galileo_output_") {}
  fs::path out() const { return dir_ / "run"; }
  // Everything in the scratch folder but the run folder itself.
  std::vector<std::string> leftovers() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_))
      if (e.path() != out()) names.push_back(e.path().filename().string());
    return names;
  }
  void earlier_run() {
    write("run/summary.json", "{\"status\": \"success\"}\n");
    write("run/trajectory_dense.csv", "old\n");
  }
};

TEST_F(Output, CommitReplacesAnEarlierRunWhole) {
  earlier_run();
  {
    OutputFolder folder(out().string());
    EXPECT_FALSE(fs::exists(out() / "trajectory.csv"));  // nothing in place before commit()
    folder.write("trajectory.csv", "new\n");
    folder.write("summary.json", "{}\n");
    folder.commit();
  }
  EXPECT_EQ(testing::ReadFile(out() / "trajectory.csv"), "new\n");
  EXPECT_EQ(testing::ReadFile(out() / "summary.json"), "{}\n");
  EXPECT_FALSE(fs::exists(out() / "trajectory_dense.csv"));  // the earlier run's file is gone
  EXPECT_EQ(leftovers(), std::vector<std::string>{});
}

TEST_F(Output, AFolderThatDoesNotExistYetIsCreatedWithItsParents) {
  const fs::path deep = dir_ / "a" / "b" / "run";
  OutputFolder folder(deep.string());
  folder.write("summary.json", "{}\n");
  folder.commit();
  EXPECT_EQ(testing::ReadFile(deep / "summary.json"), "{}\n");
}

TEST_F(Output, DroppedWithoutCommitTheEarlierRunStaysAndNothingIsLeft) {
  earlier_run();
  {
    OutputFolder folder(out().string());
    folder.write("summary.json", "{\"status\": \"half\"}\n");
  }
  EXPECT_EQ(testing::ReadFile(out() / "summary.json"), "{\"status\": \"success\"}\n");
  EXPECT_EQ(leftovers(), std::vector<std::string>{});
}

TEST_F(Output, AFullDiskFailsTheWriteAndKeepsTheEarlierRun) {
  // A file size limit stands in for a full disk; in a child, whose limit it is.
  earlier_run();
  const pid_t pid = fork();
  if (pid == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{4096, 4096};
    setrlimit(RLIMIT_FSIZE, &limit);
    try {
      OutputFolder folder(out().string());
      folder.write("trajectory.csv", std::string(1 << 20, 'x'));
      folder.commit();
      _exit(0);
    } catch (const Error& e) {
      _exit(std::string(e.what()).find("failed: File too large") != std::string::npos ? 3 : 4);
    }
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 3);
  EXPECT_EQ(testing::ReadFile(out() / "summary.json"), "{\"status\": \"success\"}\n");
  EXPECT_EQ(testing::ReadFile(out() / "trajectory_dense.csv"), "old\n");
  EXPECT_EQ(leftovers(), std::vector<std::string>{});
}

TEST_F(Output, RefusesToReplaceWhatIsNotAnEarlierRun) {
  write("run/notes.txt", "mine\n");
  try {
    OutputFolder folder(out().string());
    ADD_FAILURE() << "a folder of someone else's files was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("is not a Galileo output folder"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(testing::ReadFile(out() / "notes.txt"), "mine\n");
  const std::string file = write("plain", "x");
  EXPECT_THROW(OutputFolder{file}, Error);
  EXPECT_THROW(OutputFolder{""}, Error);
  EXPECT_EQ(leftovers(), std::vector<std::string>{"plain"});
}

TEST_F(Output, ConcurrentRunsLeaveOneRunsFiles) {
  for (int round = 0; round < 20; ++round) {
    std::vector<std::thread> runs;
    for (int id = 0; id < 4; ++id)
      runs.emplace_back([this, id] {
        OutputFolder folder(out().string());
        for (const char* name : {"a.csv", "b.csv", "summary.json"})
          folder.write(name, std::to_string(id));
        folder.commit();
      });
    for (auto& t : runs) t.join();
    const std::string id = testing::ReadFile(out() / "summary.json");
    ASSERT_FALSE(id.empty());
    EXPECT_EQ(testing::ReadFile(out() / "a.csv"), id);
    EXPECT_EQ(testing::ReadFile(out() / "b.csv"), id);
    EXPECT_EQ(leftovers(), std::vector<std::string>{});
  }
}

TEST_F(Output, AKilledRunsStagingFolderIsRemovedALiveOnesKept) {
  char host[256] = "";
  ASSERT_EQ(gethostname(host, sizeof host - 1), 0);
  const pid_t gone = fork();
  if (gone == 0) _exit(0);
  waitpid(gone, nullptr, 0);
  const std::string prefix = ".run.partial." + std::string(host) + ".";
  const std::string dead = write(prefix + std::to_string(gone) + ".0/summary.json", "{}");
  const std::string alive = write(prefix + std::to_string(getppid()) + ".0/summary.json", "{}");
  {
    OutputFolder folder(out().string());
    folder.commit();
  }
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(alive));
}

TEST(WriteFileAtomically, RefusesAFolderWithThatReason) {
  try {
    write_file_atomically(fs::temp_directory_path().string(), "x");
    ADD_FAILURE() << "a folder was written over";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("it is a folder"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace galileo
