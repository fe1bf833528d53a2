// Hostile-but-fair files (issue 20 items 3, 4, 7): every time loop is bounded by its inputs
// (physics::stepBound; the simulate --initial t = 1e300 hang), no non-finite figure is written
// or reported (millimetres, 1e6 m/s), and the sharp edges: a UTF-8 BOM, binary junk and
// megabyte fields never echoed, quoted ids, model YAML duplicate keys and missing sections,
// audit progress on large inputs.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "../tool_run.h"
#include "topspin/io/plausibility.h"
#include "topspin/io/printable.h"
#include "topspin/io/trajectory_csv.h"
#include "topspin/physics/model.h"
#include "topspin/physics/propagator.h"
#include "topspin/sim/scene.h"
#include "topspin/pantilt/pan_tilt.h"

using namespace topspin;
namespace fs = std::filesystem;

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

class Hostile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("topspin_hostile_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string p(const std::string& n) const { return (dir_ / n).string(); }
  std::string write(const std::string& n, const std::string& text) {
    std::ofstream(p(n), std::ios::binary) << text;
    return p(n);
  }
  fs::path dir_;
};

int lineCount(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

bool plainAscii(const std::string& s) {
  for (char c : s)
    if ((static_cast<unsigned char>(c) < 0x20 && c != '\n') || static_cast<unsigned char>(c) >= 0x7f)
      return false;
  return true;
}

}  // namespace

TEST(StepBound, DerivedFromTheSpanAndZeroWhenMeaningless) {
  EXPECT_EQ(physics::stepBound(1.0, 0.01, 0), 100u);
  EXPECT_EQ(physics::stepBound(1.0, 0.01), 164u);
  EXPECT_EQ(physics::stepBound(0.0, 0.01, 3), 3u);
  for (double span : {-1.0, std::nan(""), HUGE_VAL, 1e300})
    EXPECT_EQ(physics::stepBound(span, 0.01), 0u) << span;
  for (double dt : {0.0, -0.01, std::nan(""), 1e-320})
    EXPECT_EQ(physics::stepBound(1.0, dt), 0u) << dt;
}

TEST(StepBound, TimeLoopsEndForStampsThatCannotAdvance) {
  const physics::Model m = physics::preset("topspin");
  const physics::Propagator prop(m);
  std::mt19937 rng(7);
  for (double t0 : {1e300, 1e17, 4.5e15, -1e300, 1e9}) {
    physics::BallState s;
    s.t = t0;
    s.p = Eigen::Vector3d(1.2, 0.0, 0.3);
    s.v = Eigen::Vector3d(-5.0, 0.2, 1.0);
    const auto start = std::chrono::steady_clock::now();
    physics::FlyOptions fo;
    fo.dt = 0.002;
    const auto r = prop.fly(s, fo);
    const auto e = prop.flyEuler(s, fo);
    const auto st = prop.statesAt(s, {t0 + 0.1, t0 + 0.5, t0 + 1e300});
    EXPECT_LT(secondsSince(start), 5.0) << t0;
    EXPECT_LE(r.samples.size(), physics::stepBound(fo.horizon, fo.dt, 64 + 16) + 1) << t0;
    EXPECT_EQ(st.size(), 3u);
    for (const auto& x : st) EXPECT_TRUE(x.p.allFinite()) << t0;
    (void)e;
    (void)rng;
  }
  // The simulator's measurement loop refuses such a flight instead of filling memory.
  physics::BallState s;
  s.t = 1e300;
  s.p = Eigen::Vector3d(1.2, 0.0, 0.3);
  s.v = Eigen::Vector3d(-5.0, 0.0, 1.0);
  const sim::ShotTruth truth = sim::flyShot("far", s, m);
  std::mt19937_64 rng64(1);
  EXPECT_THROW(sim::measure(truth, m, sim::MeasurementConfig{}, rng64), std::runtime_error);
  // The pan-tilt head: a stamp a day ahead or 1e300 does not step for ever.
  pantilt::PanTiltHead head(pantilt::PanTiltKinematics(Eigen::Isometry3d::Identity()),
                           pantilt::PanTiltLimits{});
  const auto start = std::chrono::steady_clock::now();
  head.advanceTo(86400.0);
  head.advanceTo(1e300);
  EXPECT_LT(secondsSince(start), 5.0);
}

TEST(StepBound, HeadCoastsLongSpansExactly) {
  // A long span is stepped until the joints settle and then coasted in closed form: the same
  // joints as stepping it in short spans (which never coast), at a limit or between them.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 6; ++trial) {
    const Eigen::Vector2d qdot(0.2 * U(rng), 0.05 * U(rng));  // some reach a limit in 20 s
    pantilt::PanTiltHead coasted(pantilt::PanTiltKinematics(Eigen::Isometry3d::Identity()),
                                pantilt::PanTiltLimits{});
    pantilt::PanTiltHead stepped = coasted;
    coasted.command(0.0, qdot);
    stepped.command(0.0, qdot);
    coasted.advanceTo(20.0);
    for (int k = 1; k <= 80; ++k) stepped.advanceTo(0.25 * k);
    EXPECT_NEAR((coasted.q() - stepped.q()).norm(), 0.0, 1e-9) << qdot.transpose();
    EXPECT_NEAR((coasted.qdot() - stepped.qdot()).norm(), 0.0, 1e-9) << qdot.transpose();
  }
}

TEST_F(Hostile, SimulateRefusesInitialStatesNoFlightCanHave) {
  struct Case {
    std::string row, expect;
  };
  const std::vector<Case> cases = {
      {"1.2,0,0.3,-5,0,1,0,0,0,1e300", "too large to step"},
      {"1.2,0,0.3,1e6,0,0,0,0,0,0", "speed 1e+06 m/s is above 40 m/s"},
      {"1370,0,300,-5,0,1,0,0,0,0", "positions look like millimetres"},
      {"1.2,0,0.3,-5,0,1,0,5000,0,0", "spin 5000 rad/s is above 1000 rad/s"},
  };
  for (const auto& c : cases) {
    const std::string in = write("init.csv", "x,y,z,vx,vy,vz,spin_x,spin_y,spin_z,t\n" + c.row + "\n");
    const auto start = std::chrono::steady_clock::now();
    const auto r = testing_tools::runTool("simulate --initial " + in + " --out " + p("o.csv"));
    EXPECT_LT(secondsSince(start), 20.0) << c.row;
    EXPECT_EQ(r.code, 2) << c.row << "\n" << r.out;
    EXPECT_EQ(lineCount(r.out), 1) << r.out;
    EXPECT_NE(r.out.find(in + ":2: "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(p("o.csv"))) << c.row;
  }
  // A sane state still flies, and every written number is finite.
  const std::string in = write("init.csv", "x,y,z,vx,vy,vz\n1.2,0,0.3,-5,0,1\n");
  const auto r = testing_tools::runTool("simulate --initial " + in + " --out " + p("o.csv"));
  ASSERT_EQ(r.code, 0) << r.out;
  const auto back = io::readTrajectoryCsv(p("o.csv"));
  ASSERT_EQ(back.size(), 1u);
  for (const auto& q : back[0].p) EXPECT_TRUE(q.allFinite());
}

TEST_F(Hostile, MillimetresAreNeverAResult) {
  // A simulated recording, scaled to millimetres: audit and tune fail with the hint, write
  // nothing; predict too.
  auto r = testing_tools::runTool("simulate --out " + p("m.csv") + " --shots 6 --seed 3");
  ASSERT_EQ(r.code, 0) << r.out;
  auto trs = io::readTrajectoryCsv(p("m.csv"));
  for (auto& tr : trs)
    for (auto& q : tr.p) q *= 1000.0;
  std::ostringstream os;
  os << "trajectory,t,x,y,z\n";
  double biggest = 0;
  for (const auto& tr : trs)
    for (size_t i = 0; i < tr.size(); ++i) {
      os << tr.id << "," << tr.t[i] << "," << tr.p[i].x() << "," << tr.p[i].y() << ","
         << tr.p[i].z() << "\n";
      biggest = std::max(biggest, tr.p[i].cwiseAbs().maxCoeff());
    }
  const std::string mm = write("mm.csv", os.str());
  for (const std::string& cmd :
       {"audit --input " + mm + " --out " + p("a") + " --no-plots --quiet",
        "tune --input " + mm + " --out " + p("t.yaml") + " --quiet",
        "predict --input " + mm + " --observe-frames 10 --out " + p("p.csv")}) {
    r = testing_tools::runTool(cmd);
    EXPECT_EQ(r.code, 2) << cmd << "\n" << r.out;
    EXPECT_NE(r.out.find("positions look like millimetres: values up to"), std::string::npos)
        << r.out.substr(r.out.size() > 2000 ? r.out.size() - 2000 : 0);
    EXPECT_EQ(r.out.find("nan"), std::string::npos);
  }
  EXPECT_FALSE(fs::exists(p("a/report.json")));
  EXPECT_FALSE(fs::exists(p("t.yaml")));
  EXPECT_FALSE(fs::exists(p("p.csv")));
  EXPECT_GT(biggest, 1000.0);
}

TEST(Plausibility, BoundsAndHints) {
  EXPECT_EQ(io::implausiblePosition(1.37, -0.76, 0.5), "");
  EXPECT_NE(io::implausiblePosition(2740, 0, 0).find("values up to 2740"), std::string::npos);
  EXPECT_EQ(io::implausiblePosition(1e7, 0, 0).find("millimetres"), std::string::npos);
  EXPECT_NE(io::implausiblePosition(0, std::nan(""), 0).find("not finite"), std::string::npos);
  EXPECT_EQ(io::implausibleVelocity(30, 0, 0), "");
  EXPECT_NE(io::implausibleVelocity(41, 0, 0), "");
  EXPECT_EQ(io::implausibleSpin(0, 900, 0), "");
  EXPECT_NE(io::implausibleSpin(0, 3000, 0).find("rpm"), std::string::npos);
  EXPECT_EQ(io::implausibleTime(1.7e9), "");
  EXPECT_NE(io::implausibleTime(1e300), "");
  EXPECT_NE(io::implausibleTime(std::nan("")), "");
}

TEST_F(Hostile, ByteOrderMarkQuotedIdsAndJunkNeverEchoed) {
  // A BOM before the header (spreadsheets) is accepted, by the reader and by predict.
  std::string rows;
  for (int i = 0; i < 30; ++i)
    rows += "\"shot, one\"," + std::to_string(i / 150.0) + "," + std::to_string(1.0 - 0.035 * i) +
            ",0," + std::to_string(0.3 + 0.01 * i - 0.0002 * i * i) + "\n";
  const std::string bom = write("bom.csv", "\xEF\xBB\xBFtrajectory,t,x,y,z\n" + rows);
  const auto t = io::readTrajectoryCsv(bom);
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].id, "shot, one");  // a quoted id with a comma
  EXPECT_EQ(t[0].size(), 30u);
  auto r = testing_tools::runTool("predict --input " + bom + " --observe-frames 10 --out " +
                                  p("bom_out.csv") + " --estimates " + p("bom_est.csv"));
  ASSERT_EQ(r.code, 0) << r.out;
  const auto back = io::readTrajectoryCsv(p("bom_out.csv"));  // the id is quoted on the way out
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].id, "shot, one");
  // Writer and reader agree on every awkward id.
  std::vector<io::Trajectory> ids;
  for (const char* id : {"a\"b", " lead", "x,y,z", "#hash", "plain"}) {
    io::Trajectory tr;
    tr.id = id;
    tr.t = {0.0};
    tr.p = {Eigen::Vector3d(0, 0, 0.5)};
    ids.push_back(tr);
  }
  io::writeTrajectoryCsv(p("ids.csv"), ids);
  const auto ids_back = io::readTrajectoryCsv(p("ids.csv"));
  ASSERT_EQ(ids_back.size(), ids.size());
  for (size_t i = 0; i < ids.size(); ++i) EXPECT_EQ(ids_back[i].id, ids[i].id);

  // Binary junk: one line, plain ASCII, short.
  std::mt19937 rng(5);
  std::string junk;
  for (int i = 0; i < 4096; ++i) junk += static_cast<char>(rng() & 0xff);
  const std::string bin = write("junk.csv", junk);
  r = testing_tools::runTool("predict --input " + bin + " --observe-frames 10 --out " + p("j.csv"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(lineCount(r.out), 1) << r.out;
  EXPECT_TRUE(plainAscii(r.out)) << io::printable(r.out, 400);
  EXPECT_LT(r.out.size(), 400u);
  // A megabyte field: the flaw is named, the field cut to ~80 characters.
  const std::string big = write("big.csv", "trajectory,t,x,y,z\n" + rows.substr(0, rows.find('\n') + 1) +
                                               "\"shot, one\",0.5," + std::string(1 << 20, '7') +
                                               "x,0,0.3\n" + rows.substr(rows.find('\n') + 1));
  r = testing_tools::runTool("predict --input " + big + " --observe-frames 10 --out " + p("b.csv"));
  EXPECT_EQ(r.code, 0) << r.out.substr(0, 400);
  EXPECT_LT(r.out.size(), 1200u) << r.out.substr(0, 400);
  EXPECT_NE(r.out.find("...(1048577 bytes)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 flawed sample dropped"), std::string::npos) << r.out;
  // Junk in a header name is escaped.
  const std::string hdr = write("hdr.csv", "trajectory,t,x,y,z,spin\x1b[31m\n");
  r = testing_tools::runTool("predict --input " + hdr + " --observe-frames 10 --out " + p("h.csv"));
  EXPECT_NE(r.code, 0);
  EXPECT_TRUE(plainAscii(r.out)) << io::printable(r.out, 400);
}

TEST(ModelYaml, DuplicateKeysAndMissingSectionsAreNamed) {
  auto error = [](const std::string& yaml) {
    try {
      physics::modelFromYaml(yaml, "m.yaml");
    } catch (const physics::ModelError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("flight:\n  k_d: 0.1\n  k_m: 0.002\n  k_d: 0.2\n")
                .find("m.yaml: flight.k_d appears twice (lines 2 and 4)"),
            std::string::npos)
      << error("flight:\n  k_d: 0.1\n  k_m: 0.002\n  k_d: 0.2\n");
  EXPECT_NE(error("flight:\n  k_d: 0.1\nball:\n  mass: 0.0027\nflight:\n  k_m: 0.1\n")
                .find("flight appears twice (lines 1 and 5)"),
            std::string::npos);
  // A complete model (it names itself) with a section cut off.
  const std::string full = physics::modelToYaml(physics::preset("chen2010"));
  EXPECT_EQ(error(full), "");
  const std::string cut = full.substr(0, full.find("rebound:"));
  EXPECT_NE(error(cut).find("section 'rebound' is missing"), std::string::npos) << error(cut);
  // Partial models keep working.
  EXPECT_EQ(error("base: chen2010\nflight:\n  k_d: 0.13\n"), "");
  EXPECT_EQ(error("flight:\n  k_d: 0.13\n"), "");
  // Junk keys are escaped.
  EXPECT_TRUE(plainAscii(error("flight:\n  \"k\\x1b[31m\": 1\n")));
}

TEST_F(Hostile, AuditShowsProgressOnLargeInputs) {
  auto r = testing_tools::runTool("simulate --out " + p("s.csv") + " --shots 20 --seed 4");
  ASSERT_EQ(r.code, 0) << r.out;
  r = testing_tools::runTool("audit --input " + p("s.csv") + " --out " + p("a") +
                             " --folds 2 --max-findings 0 --no-plots");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("[audit]   20/20 trajectories fitted"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[audit]   10/20 trajectories fitted"), std::string::npos) << r.out;
}
