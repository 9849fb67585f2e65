// The error kinds and the exit codes main() returns for them (e.exit_code() through the
// base class, as main catches them), which a batch scheduler records and the README lists.
#include "core/error.hpp"

#include <gtest/gtest.h>

#include <cctype>
#include <set>
#include <string>

#include "common/scratch.hpp"

namespace efference {
namespace {

int code_of(const Error& e) { return e.exit_code(); }

TEST(Errors, EachKindHasItsExitCode) {
  EXPECT_EQ(code_of(UsageError("u")), 2);
  EXPECT_EQ(code_of(ConfigError("c")), 2);
  EXPECT_EQ(code_of(InputError("i")), 2);
  EXPECT_EQ(code_of(PhysicsError("p")), 3);
  EXPECT_EQ(code_of(IoError("o")), 74);
  EXPECT_EQ(code_of(ToolError("t")), 69);
  EXPECT_EQ(code_of(ResourceError("r")), 71);
  EXPECT_EQ(code_of(Interrupted("s")), 75);
  EXPECT_EQ(code_of(Error("a kind nobody named")), 70);
}

// Code that handles bad input (analyse skips a bad file, for one) must not take a diverged
// simulation for it, and main's catch of Error must still see it.
TEST(Errors, PhysicsDivergenceIsNeitherInputNorIo) {
  auto thrown = [] { throw PhysicsError("World: physics diverged at t = 1.5"); };
  EXPECT_THROW(
      {
        try {
          thrown();
        } catch (const InputError&) {
          ADD_FAILURE() << "caught as InputError";
        } catch (const IoError&) {
          ADD_FAILURE() << "caught as IoError";
        }
      },
      Error);
}

// The README's table after "exit codes:" names every code main() can return for an error
// (70: any other exception).
TEST(Errors, ReadmeListsEveryExitCode) {
  const std::string readme = testing::slurp(std::string(EFFERENCE_SOURCE_DIR) + "/README.md");
  // Plain parsing, not <regex>: GCC 12's regex headers trip -Wmaybe-uninitialized under
  // the sanitizer build.
  const std::size_t from = readme.find("exit codes:");
  ASSERT_NE(from, std::string::npos);
  const std::size_t to = readme.find('.', from);
  ASSERT_NE(to, std::string::npos);
  const std::string sentence = readme.substr(from + 11, to - from - 11);
  std::set<int> listed;
  for (std::size_t i = 0; i < sentence.size(); ++i) {
    const bool starts = std::isdigit(static_cast<unsigned char>(sentence[i])) &&
                        (i == 0 || !std::isalnum(static_cast<unsigned char>(sentence[i - 1])));
    if (!starts) continue;
    std::size_t j = i;
    while (j < sentence.size() && std::isdigit(static_cast<unsigned char>(sentence[j]))) ++j;
    if (j < sentence.size() && sentence[j] == ' ')
      listed.insert(std::stoi(sentence.substr(i, j - i)));
    i = j;
  }
  for (int code : {code_of(UsageError("")), code_of(PhysicsError("")), code_of(IoError("")),
                   code_of(ToolError("")), code_of(ResourceError("")), code_of(Interrupted("")),
                   code_of(Error(""))})
    EXPECT_EQ(listed.count(code), 1u) << code << " not in: " << sentence;
}

}  // namespace
}  // namespace efference
