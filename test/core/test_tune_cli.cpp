// `topspin tune` end to end on a small simulated CSV written here: it writes a model YAML that
// loads, and a report; bad input (too few flights, unknown objective or parameter, a bag
// without the topic or not a bag, overwriting the input) is a one-line error, exit non-zero;
// the learnt spin prior through tune and predict; bench playback bad input.
#include <gtest/gtest.h>
#include "../tool_run.h"

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "topspin/io/trajectory_csv.h"
#include "topspin/physics/model.h"
#include "topspin/physics/propagator.h"

namespace fs = std::filesystem;
using namespace topspin;

namespace {

using Result = topspin::testing_tools::ToolResult;

Result run(const std::string& args) {
  return topspin::testing_tools::runTool("tune " + args);
}

std::string dir() {
  const fs::path d = fs::temp_directory_path() / ("topspin_tune_cli_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d.string();
}

/// `n` shots of the chen2010 model with restitution `e`, 1.5 mm noise (seeded).
std::string writeShots(const std::string& path, int n, double e, unsigned seed) {
  physics::Model m = physics::preset("chen2010");
  m.rebound.restitution = e;
  physics::Propagator prop(m);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<io::Trajectory> trs;
  for (int i = 0; i < n; ++i) {
    physics::BallState s;
    s.p = Eigen::Vector3d(1.5, 0.3 * u(rng), 0.3 + 0.03 * u(rng));
    s.v = Eigen::Vector3d(-5.0 + 0.4 * u(rng), 0.3 * u(rng), 1.6 + 0.2 * u(rng));
    s.w = Eigen::Vector3d(0, -80 + 40 * u(rng), 10 * u(rng));
    std::vector<double> t;
    for (int k = 0; k < 120; ++k) t.push_back(k / 180.0);
    const auto st = prop.statesAt(s, t, 0.002);
    io::Trajectory tr;
    tr.id = "s" + std::to_string(i);
    tr.has_spin = true;
    tr.spin = s.w;
    for (size_t k = 0; k < st.size() && st[k].p.x() > -1.9; ++k) {
      tr.t.push_back(t[k]);
      tr.p.push_back(st[k].p + 0.0015 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
    }
    trs.push_back(tr);
  }
  io::writeTrajectoryCsv(path, trs);
  return path;
}

}  // namespace

TEST(TuneCli, WritesAModelThatLoadsAndAReport) {
  const std::string d = dir();
  const std::string csv = writeShots(d + "/shots.csv", 5, 0.88, 4242);
  const Result r = run("--input " + csv + " --out " + d + "/m.yaml --report " + d +
                       "/r.json --model chen2010 --fit e,kd --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  const physics::Model m = physics::loadModel(d + "/m.yaml");
  EXPECT_NEAR(m.rebound.restitution, 0.88, 0.02);
  std::ifstream in(d + "/r.json");
  const std::string json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(json.find("\"restitution\": {\"initial\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"sigma\""), std::string::npos);
  fs::remove_all(d);
}

// --pre-bounce: the flight alone; the rebound of the written model is the base's, whatever the
// world's (0.88 here against chen2010's), and the restitution is not reported as fitted.
TEST(TuneCli, PreBounceFitsTheFlightAndKeepsTheBaseRebound) {
  const std::string d = dir();
  const std::string csv = writeShots(d + "/shots.csv", 5, 0.88, 4243);
  const Result r = run("--input " + csv + " --out " + d + "/m.yaml --model chen2010 --fit kd "
                       "--pre-bounce --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.find("restitution"), std::string::npos) << r.out;
  const physics::Model base = physics::preset("chen2010");
  const physics::Model m = physics::loadModel(d + "/m.yaml");
  EXPECT_EQ(m.rebound.restitution, base.rebound.restitution);
  EXPECT_NEAR(m.flight.k_d, base.flight.k_d, 0.05 * base.flight.k_d);  // the world's drag
  fs::remove_all(d);
}

TEST(TuneCli, BadInputIsAOneLineError) {
  const std::string d = dir();
  const std::string csv = writeShots(d + "/two.csv", 2, 0.9, 7);
  struct Case {
    std::string args, needle;
  };
  const std::vector<Case> cases = {
      {"--input " + csv + " --out " + d + "/m.yaml", "too few flights"},
      {"--input " + csv + " --out " + d + "/m.yaml --objective maximin", "--objective"},
      {"--input " + csv + " --out " + d + "/m.yaml --fit e,wind --min-flights 1", "wind"},
      {"--input " + csv + " --out " + csv, "overwrite"},
      {"--input " + d + "/none.csv --out " + d + "/m.yaml", "no such file"},
      {"--input " + csv + " --out " + d + "/m.yaml --report " + d + "/r.txt", ".md or .json"},
      {"--input " + csv + " --out " + d + "/m.yaml --pre-bounce --fit e,kd,mu --min-flights 1",
       "--pre-bounce fits the flight only"},
  };
  for (const auto& c : cases) {
    const Result r = run(c.args);
    EXPECT_NE(r.code, 0) << c.args;
    EXPECT_NE(r.out.find(c.needle), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_FALSE(fs::exists(d + "/m.yaml")) << c.args;
  }
  // A file named .bag that is not a bag.
  { std::ofstream(d + "/junk.bag") << "not a bag\n"; }
  const Result b = run("--input " + d + "/junk.bag --out " + d + "/m.yaml");
  EXPECT_NE(b.code, 0);
  EXPECT_NE(b.out.find("junk.bag"), std::string::npos) << b.out;
  fs::remove_all(d);
}

// `topspin predict --observe-fraction F` (the real-balls protocol: observe the first 30 % of
// each flight): each trajectory is cut at its own ceil(F n); one of the two flags is required.
TEST(TuneCli, PredictObservesAFractionOfEachTrajectory) {
  const std::string d = dir();
  const std::string csv = writeShots(d + "/shots.csv", 3, 0.9, 99);
  const auto in = io::readTrajectoryCsv(csv);
  const std::string tool = std::string(TOPSPIN_TOOL) + " predict ";
  auto predict = [&](const std::string& args) {
    const std::string cmd = tool + args + " 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    std::string out;
    std::array<char, 4096> buf;
    while (size_t n = fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
    const int status = pclose(p);
    return Result{WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
  };
  const Result ok = predict("--input " + csv + " --observe-fraction 0.3 --out " + d + "/p.csv");
  ASSERT_EQ(ok.code, 0) << ok.out;
  const auto out = io::readTrajectoryCsv(d + "/p.csv");
  ASSERT_EQ(out.size(), in.size());
  for (size_t i = 0; i < in.size(); ++i) {
    const size_t observed = static_cast<size_t>(std::ceil(0.3 * in[i].size()));
    EXPECT_EQ(out[i].size(), in[i].size() - observed) << in[i].id;
    EXPECT_DOUBLE_EQ(out[i].t.front(), in[i].t[observed]) << in[i].id;
  }
  const Result both = predict("--input " + csv + " --observe-fraction 0.3 --observe-frames 10 "
                              "--out " + d + "/q.csv");
  EXPECT_NE(both.code, 0);
  EXPECT_NE(both.out.find("one of --observe-frames"), std::string::npos) << both.out;
  const Result none = predict("--input " + csv + " --out " + d + "/q.csv");
  EXPECT_NE(none.code, 0);
  const Result big = predict("--input " + csv + " --observe-fraction 1.5 --out " + d + "/q.csv");
  EXPECT_NE(big.code, 0);
  EXPECT_NE(big.out.find("--observe-fraction"), std::string::npos) << big.out;
  fs::remove_all(d);
}

// `tune --learn-spin-prior` writes the latent spins' distribution into the model YAML, which
// still loads; `predict --spin-prior` uses it, and is a one-line error where it cannot.
TEST(TuneCli, LearntSpinPriorIsWrittenAndUsedByPredict) {
  const std::string d = dir();
  const std::string csv = writeShots(d + "/shots.csv", 5, 0.9, 515);
  const Result r = run("--input " + csv + " --out " + d + "/m.yaml --model chen2010 --fit e "
                       "--no-spin --learn-spin-prior --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(d + "/m.yaml");
  const std::string yaml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_NE(yaml.find("spin_prior:"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("flights: 5"), std::string::npos) << yaml;
  EXPECT_NO_THROW(physics::loadModel(d + "/m.yaml"));
  const std::string predict = "predict --input " + csv + " --observe-fraction 0.3 --out " + d;
  const Result ok = topspin::testing_tools::runTool(predict + "/p.csv --model " + d +
                                                    "/m.yaml --spin-prior");
  EXPECT_EQ(ok.code, 0) << ok.out;
  for (const std::string& bad : {std::string(" --model chen2010 --spin-prior"),
                                 " --model " + d + "/m.yaml --spin-prior --spin-source none"}) {
    const Result b = topspin::testing_tools::runTool(predict + "/q.csv" + bad);
    EXPECT_EQ(b.code, 2) << bad;
    EXPECT_NE(b.out.find("--spin-prior"), std::string::npos) << b.out;
    EXPECT_EQ(std::count(b.out.begin(), b.out.end(), '\n'), 1) << b.out;
    EXPECT_FALSE(fs::exists(d + "/q.csv"));
  }
  fs::remove_all(d);
}

// `bench playback` needs a readable bag: a missing flag or a file that is not a bag is a
// one-line error (the scoring itself: test_playback_score, rostest playback_bench).
TEST(TuneCli, BenchPlaybackBadInputIsAOneLineError) {
  const std::string d = dir();
  { std::ofstream(d + "/junk.bag") << "not a bag\n"; }
  for (const std::string& args : {std::string("bench playback"),
                                  "bench playback --bag " + d + "/junk.bag",
                                  "bench playback --bag " + d + "/junk.bag --min-observed -1"}) {
    const Result b = topspin::testing_tools::runTool(args);
    EXPECT_EQ(b.code, 2) << args << "\n" << b.out;
    EXPECT_EQ(std::count(b.out.begin(), b.out.end(), '\n'), 1) << b.out;
  }
  fs::remove_all(d);
}
