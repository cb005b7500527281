// The bad-input corpus as files (tests/bad_input/): inputs the fuzz driver (tests/fuzz/) found
// breaking rnsim's contract for bad input, each now refused with the error class and a message
// substring that tests/bad_input/cases.txt gives for it, through the same calls as the CLI
// (tests/fuzz/cli_inputs.hpp). The hand-written URDF cases stay in urdf_test.cpp.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "engine/error.hpp"
#include "tests/fuzz/cli_inputs.hpp"
#include "tests/support/temp_dir.hpp"

namespace rnsim {
namespace {

using ::testing::HasSubstr;

const std::string kDir = std::string(RNSIM_SOURCE_DIR) + "/tests/bad_input";

struct Case {
  std::string file, kind, type, substring;
};

// cases.txt: "FILE | KIND | ERROR CLASS | MESSAGE SUBSTRING" per line; '#' starts a comment line
std::vector<Case> cases() {
  std::vector<Case> out;
  std::ifstream f(kDir + "/cases.txt");
  for (std::string line; std::getline(f, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields;
    std::size_t b = 0;
    for (int k = 0; k < 3; ++k) {
      const std::size_t bar = line.find(" | ", b);
      fields.push_back(line.substr(b, bar == std::string::npos ? std::string::npos : bar - b));
      b = bar == std::string::npos ? line.size() : bar + 3;
    }
    fields.push_back(line.substr(b));
    out.push_back({fields[0], fields[1], fields[2], fields[3]});
  }
  return out;
}

TEST(BadInputFiles, EachIsRefusedWithItsErrorClassAndMessage) {
  const std::vector<Case> all = cases();
  ASSERT_FALSE(all.empty()) << kDir << "/cases.txt";
  test::TempDir scratch("rnsim-bad-input-");
  for (const Case& c : all) {
    SCOPED_TRACE(c.file);
    const auto kind = fuzz::kindFromName(c.kind);
    ASSERT_TRUE(kind) << "kind '" << c.kind << "'";
    ASSERT_TRUE(std::filesystem::is_regular_file(kDir + "/" + c.file));
    const fuzz::Outcome o = fuzz::judge(*kind, kDir + "/" + c.file, scratch.path());
    EXPECT_EQ(o.category, fuzz::Outcome::Refused) << o.problem << ": " << o.type << ": " << o.message;
    EXPECT_EQ(o.type, "rnsim::" + c.type) << o.message;
    EXPECT_THAT(o.message, HasSubstr(c.substring));
  }
}

TEST(BadInputFiles, EveryFileHasItsCase) {
  std::set<std::string> listed;
  for (const Case& c : cases()) listed.insert(c.file);
  for (const auto& e : std::filesystem::directory_iterator(kDir)) {
    const std::string name = e.path().filename().string();
    if (name == "cases.txt") continue;
    EXPECT_TRUE(listed.count(name)) << name << " has no line in cases.txt";
  }
}

// what() of every rnsim error is one line: control characters quoted from a file (or in a YAML
// parser's message) are written \xNN; a tab, and bytes of UTF-8 text, stay as they are
TEST(ErrorText, IsOneLineWhateverItQuotes) {
  EXPECT_STREQ(InputError("a\nb\rc").what(), "a\\x0Ab\\x0Dc");
  EXPECT_STREQ(ModelError(std::string("x\0y\x01\x1F\x7F", 6)).what(), "x\\x00y\\x01\\x1F\\x7F");
  EXPECT_STREQ(IoError("tab\there, caf\xC3\xA9").what(), "tab\there, caf\xC3\xA9");
  EXPECT_STREQ(NumericalError(std::string("plain")).what(), "plain");
}

}  // namespace
}  // namespace rnsim
