// docs/errors.md promises a test for every kind of bad input it lists: each row must name
// at least one test (a GoogleTest `Suite.Name` or a pytest `test_file.py::test_name`), every
// test named must exist, and the table keeps at least 20 kinds.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "testing/cli.hpp"
#include "testing/testing.hpp"

namespace galileo {
namespace {

namespace fs = std::filesystem;

// "Suite.Name" of every TEST, TEST_F and TEST_P under tests/, and "file.py::test_name" of
// every pytest test function of tests/python/.
std::set<std::string> defined_tests() {
  std::set<std::string> out;
  const std::regex def(R"(TEST(?:_F|_P)?\(\s*(\w+),\s*(\w+)\s*\))");
  const std::regex py(R"(\ndef (test_\w+)\()");
  for (const auto& e : fs::recursive_directory_iterator(testing::SourcePath("tests"))) {
    const std::string ext = e.path().extension().string();
    if (ext != ".cpp" && ext != ".py") continue;
    const std::string text = testing::ReadFile(e.path());
    if (ext == ".py") {
      for (std::sregex_iterator m(text.begin(), text.end(), py), end; m != end; ++m)
        out.insert(e.path().filename().string() + "::" + (*m)[1].str());
      continue;
    }
    for (std::sregex_iterator m(text.begin(), text.end(), def), end; m != end; ++m)
      out.insert((*m)[1].str() + "." + (*m)[2].str());
  }
  return out;
}

TEST(Docs, TheBadInputTableNamesOnlyTestsThatExist) {
  const std::string doc = testing::ReadFile(testing::SourcePath("docs/errors.md"));
  ASSERT_FALSE(doc.empty());
  const std::set<std::string> tests = defined_tests();
  ASSERT_GT(tests.size(), 100u) << "the test sources were not found";
  const std::regex row(R"(^\| (\d+) \|)");
  const std::regex name(R"(`(?:([A-Z]\w*)\.([A-Z]\w*)|(test_\w+\.py::test_\w+))`)");
  std::istringstream lines(doc);
  std::string line;
  int rows = 0;
  while (std::getline(lines, line)) {
    if (!std::regex_search(line, row)) continue;
    ++rows;
    // The last cell holds the tests.
    const std::string cell = line.substr(line.rfind('|', line.size() - 2));
    int named = 0;
    for (std::sregex_iterator m(cell.begin(), cell.end(), name), end; m != end; ++m, ++named) {
      const std::string test =
          (*m)[3].matched ? (*m)[3].str() : (*m)[1].str() + "." + (*m)[2].str();
      EXPECT_TRUE(tests.count(test)) << "docs/errors.md names " << test << ", which is no test:\n"
                                     << line;
    }
    EXPECT_GT(named, 0) << "a row without a test:\n" << line;
  }
  EXPECT_GE(rows, 20);
}

}  // namespace
}  // namespace galileo
