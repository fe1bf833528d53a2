// `topspin bench accuracy` refuses bad flags with a one-line reason; a two-shot 001 run prints
// every method scored on every shot beside the Cramér-Rao floors, with the spin-known floor
// below the floor of spin from the trajectory.
#include <gtest/gtest.h>

#include <cstdlib>
#include <sstream>
#include <string>

#include "../tool_run.h"

namespace {

using Result = topspin::testing_tools::ToolResult;

Result run(const std::string& args) {
  return topspin::testing_tools::runTool("bench accuracy " + args);
}

/// The first number after `key` on its line (the along-table mean of a row) [mm].
double firstNumberAfter(const std::string& out, const std::string& key) {
  const std::size_t at = out.find(key);
  if (at == std::string::npos) return -1.0;
  const std::size_t bar = out.find('|', at);
  return std::strtod(out.c_str() + bar + 1, nullptr);
}

}  // namespace

TEST(AccuracyBenchCli, BadFlags) {
  for (const char* bad : {"--only 003", "--cut001 middle", "--noise001-reading max",
                          "--shots001 0", "--frobnicate"}) {
    const Result r = run(bad);
    EXPECT_EQ(r.code, 2) << bad << ": " << r.out;
    EXPECT_NE(r.out.find("error"), std::string::npos) << bad << ": " << r.out;
  }
}

TEST(AccuracyBenchCli, Protocol001ScoresEveryShotBesideTheFloors) {
  const Result r = run("--only 001 --shots001 2");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.find("002 verification"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("001 Table I: 2 shots"), std::string::npos) << r.out;
  // Every method accounts for both shots (on the table, off it, lowest point or no estimate).
  std::istringstream lines(r.out);
  std::string line;
  int rows = 0;
  while (std::getline(lines, line)) {
    if (line.find("on table,") == std::string::npos) continue;
    ++rows;
    int on = 0, off = 0, low = 0, none = 0;
    const std::size_t at = line.rfind('|');
    ASSERT_EQ(std::sscanf(line.c_str() + at + 1, " %d on table, %d off, %d lowest point, %d",
                          &on, &off, &low, &none),
              4)
        << line;
    EXPECT_EQ(on + off + low + none, 2) << line;
  }
  EXPECT_EQ(rows, 6) << r.out;
  const double known = firstNumberAfter(r.out, "floor: spin known");
  const double prior = firstNumberAfter(r.out, "floor: spin from trajectory, prior");
  EXPECT_GT(known, 0.0) << r.out;
  EXPECT_LT(known, prior) << r.out;
}
