// `topspin audit` end to end through the real executable: the report's contract keys, the
// extended model YAML, plots, and bad input (a clear one-line error, nothing written).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "topspin/physics/model.h"

namespace fs = std::filesystem;

namespace {

struct ToolRun {
  int rc = -1;
  std::string output;
};

ToolRun tool(const std::string& args) {
  const std::string cmd = std::string(TOPSPIN_TOOL) + " " + args + " 2>&1";
  ToolRun r;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  while (p && fgets(buf, sizeof(buf), p)) r.output += buf;
  const int status = p ? pclose(p) : -1;
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

class AuditCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("topspin_audit_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(AuditCli, FindsAHiddenTableOffsetAndWritesTheContract) {
  const fs::path in = dir_ / "in.csv", out = dir_ / "out";
  ToolRun s = tool("simulate --out " + in.string() +
               " --shots 14 --seed 9 --spin-max 300 --effects table_offset=0.015");
  ASSERT_EQ(s.rc, 0) << s.output;
  const std::string before = slurp(in);
  ToolRun a = tool("audit --input " + in.string() + " --out " + out.string() + " --quiet");
  ASSERT_EQ(a.rc, 0) << a.output;
  EXPECT_EQ(slurp(in), before) << "the input must not change";
  const std::string json = slurp(out / "report.json");
  for (const char* key : {"\"verdict\"", "\"base_rmse_m\"", "\"findings\"", "\"final_rmse_m\"",
                          "\"effect\"", "\"parameters\"", "\"rmse_before_m\"", "\"rmse_after_m\"",
                          "\"evidence\""})
    EXPECT_NE(json.find(key), std::string::npos) << key;
  EXPECT_NE(json.find("\"effect\": \"table_offset\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"verdict\": \"explained\""), std::string::npos) << json;
  // The extended model loads back and carries the offset.
  const topspin::physics::Model m = topspin::physics::loadModel((out / "model.yaml").string());
  EXPECT_NEAR(m.table.surface_z, 0.015, 0.003);
  const std::string md = slurp(out / "report.md");
  EXPECT_NE(md.find("table_offset"), std::string::npos);
  // Plots, or a sentence saying why there are none.
  EXPECT_TRUE(fs::exists(out / "residuals_z.png") ||
              md.find("Plots were not made") != std::string::npos);
  EXPECT_TRUE(fs::exists(out / "residuals.csv"));
}

TEST_F(AuditCli, BadRowIsAOneLineErrorWithItsLineAndNothingIsWritten) {
  const fs::path in = dir_ / "bad.csv", out = dir_ / "out";
  {
    std::ofstream f(in);
    f << "trajectory,t,x,y,z\n";
    for (int k = 0; k < 3; ++k) f << "a," << k * 0.01 << ",1,0,0.3\n";
    f << "a,0.03,1,nan,0.3\n";
  }
  ToolRun a = tool("audit --input " + in.string() + " --out " + out.string());
  EXPECT_NE(a.rc, 0);
  EXPECT_NE(a.output.find(":5:"), std::string::npos) << a.output;
  EXPECT_EQ(std::count(a.output.begin(), a.output.end(), '\n'), 1) << a.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(AuditCli, RefusesBadFlagsTooFewTrajectoriesAndBags) {
  const fs::path in = dir_ / "few.csv", out = dir_ / "out";
  {
    std::ofstream f(in);
    f << "trajectory,t,x,y,z\n";
    for (int k = 0; k < 20; ++k) f << "a," << k * 0.01 << "," << 1 - 0.05 * k << ",0,0.3\n";
  }
  ToolRun few = tool("audit --input " + in.string() + " --out " + out.string() + " --quiet");
  EXPECT_NE(few.rc, 0);
  EXPECT_NE(few.output.find("at least"), std::string::npos) << few.output;
  ToolRun same = tool("audit --input " + in.string() + " --out " + in.string());
  EXPECT_NE(same.rc, 0);
  ToolRun off = tool("audit --input " + in.string() + " --out " + out.string() +
                 " --frame-offset 1,2");
  EXPECT_NE(off.rc, 0);
  EXPECT_NE(off.output.find("frame-offset"), std::string::npos) << off.output;
  ToolRun bag = tool("audit --input " + (dir_ / "x.bag").string() + " --out " + out.string());
  EXPECT_NE(bag.rc, 0);
  EXPECT_NE(bag.output.find("bag"), std::string::npos) << bag.output;
  ToolRun cand = tool("audit --input " + in.string() + " --out " + out.string() +
                  " --candidates drag,unicorns");
  EXPECT_NE(cand.rc, 0);
  EXPECT_NE(cand.output.find("unicorns"), std::string::npos) << cand.output;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
