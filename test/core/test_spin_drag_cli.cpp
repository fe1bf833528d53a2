// `topspin tune --fit-spin-drag` end to end on a small simulated CSV written here (a world with
// a seeded random c_DS): the YAML carries c_DS and its σ in the header line, the report lists
// c_DS; a constant-coefficient base model is a one-line error, nothing written.
#include <gtest/gtest.h>
#include "../tool_run.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "topspin/io/trajectory_csv.h"
#include "topspin/physics/model.h"
#include "topspin/physics/propagator.h"

namespace fs = std::filesystem;
using namespace topspin;

namespace {

/// 6 shots of `m` with spins of random axis and 50-300 rad/s, 1.5 mm noise (seeded).
void writeShots(const std::string& path, const physics::Model& m, unsigned seed) {
  physics::Propagator prop(m);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<io::Trajectory> trs;
  for (int i = 0; i < 6; ++i) {
    physics::BallState s;
    s.p = Eigen::Vector3d(1.5, 0.3 * u(rng), 0.3 + 0.03 * u(rng));
    s.v = Eigen::Vector3d(-5.0 + 0.4 * u(rng), 0.3 * u(rng), 1.7 + 0.15 * u(rng));
    s.w = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized() * (175.0 + 125.0 * u(rng));
    std::vector<double> t;
    for (int k = 0; k < 110; ++k) t.push_back(k / 180.0);
    const auto st = prop.statesAt(s, t, 0.002);
    io::Trajectory tr;
    tr.id = "s" + std::to_string(i);
    tr.has_spin = true;
    tr.spin = s.w;
    for (size_t k = 0; k < st.size() && st[k].p.x() > -1.9 && st[k].p.z() > 0.0; ++k) {
      tr.t.push_back(t[k]);
      tr.p.push_back(st[k].p + 0.0015 * Eigen::Vector3d(g(rng), g(rng), g(rng)));
    }
    trs.push_back(tr);
  }
  io::writeTrajectoryCsv(path, trs);
}

}  // namespace

TEST(SpinDragCli, FitsCdsAndWritesItWithItsSigma) {
  const fs::path d = fs::temp_directory_path() / ("topspin_spin_drag_cli_" + std::to_string(getpid()));
  fs::create_directories(d);
  std::mt19937 rng(5150);
  physics::Model world = physics::preset("topspin");
  world.flight.c_DS = std::uniform_real_distribution<double>(0.1, 0.35)(rng);
  const std::string csv = (d / "shots.csv").string(), yaml = (d / "m.yaml").string();
  writeShots(csv, world, 77);
  const auto r = topspin::testing_tools::runTool("tune --input " + csv + " --out " + yaml +
                                                 " --report " + (d / "r.md").string() +
                                                 " --fit e,kd --fit-spin-drag --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  const physics::Model m = physics::loadModel(yaml);
  std::ifstream in(yaml);
  std::string header;
  std::getline(in, header);
  const size_t at = header.find(" c_DS ");
  ASSERT_NE(at, std::string::npos) << header;
  double value = NAN, sigma = NAN;
  ASSERT_EQ(std::sscanf(header.c_str() + at, " c_DS %lf +- %lf", &value, &sigma), 2) << header;
  EXPECT_EQ(std::round(m.flight.c_DS * 1e5), std::round(value * 1e5));
  EXPECT_GT(sigma, 0.0);
  EXPECT_LT(std::fabs(m.flight.c_DS - world.flight.c_DS), 3.0 * sigma + 1e-3)
      << "true " << world.flight.c_DS << " fitted " << m.flight.c_DS << " sigma " << sigma;
  std::ifstream rep(d / "r.md");
  const std::string md((std::istreambuf_iterator<char>(rep)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("| c_DS |"), std::string::npos) << md;
  // A constant-coefficient base cannot carry the term: one-line error, nothing written.
  fs::remove(yaml);
  const auto bad = topspin::testing_tools::runTool("tune --input " + csv + " --out " + yaml +
                                                   " --model chen2010 --fit-spin-drag --quiet");
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.out.find("spin_axis_dependent"), std::string::npos) << bad.out;
  EXPECT_FALSE(fs::exists(yaml));
  fs::remove_all(d);
}
