// `topspin bench vision` answers --help and refuses bad flags with a one-line reason; a
// one-shot run prints the accuracy report (times are reported by Google Benchmark, never
// asserted).
#include <gtest/gtest.h>

#include "../tool_run.h"
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace {

using Result = topspin::testing_tools::ToolResult;

Result run(const std::string& args) {
  return topspin::testing_tools::runTool("bench vision " + args);
}

TEST(VisionBenchCli, HelpAndBadFlags) {
  const Result help = run("--help");
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("usage: topspin bench vision"), std::string::npos) << help.out;
  for (const char* bad : {"--shots 0", "--shots x", "--frobnicate", "--shots"}) {
    const Result r = run(bad);
    EXPECT_EQ(r.code, 2) << bad << ": " << r.out;
    EXPECT_NE(r.out.find("error"), std::string::npos) << bad << ": " << r.out;
  }
  const Result missing = run("--rig /nonexistent/cameras.yaml");
  EXPECT_NE(missing.code, 0);
  EXPECT_NE(missing.out.find("/nonexistent/cameras.yaml"), std::string::npos) << missing.out;
}

TEST(VisionBenchCli, OneShotReportsTheAccuracy) {
  const Result r = run("--shots 1 --rig " + std::string(TOPSPIN_SOURCE_DIR) +
                       "/config/cameras.yaml --benchmark_filter=vision/triangulate "
                       "--benchmark_min_time=0.01");
  ASSERT_EQ(r.code, 0) << r.out;
  const std::size_t at = r.out.find("triangulation_rmse_m");
  ASSERT_NE(at, std::string::npos) << r.out;
  const double rmse = std::stod(r.out.substr(at + 20));
  EXPECT_GT(rmse, 0.0);
  EXPECT_LT(rmse, 0.002);
}

}  // namespace
