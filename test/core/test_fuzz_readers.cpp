// Fuzz (issue 20 "Also"): seeded random mutations of good inputs into the trajectory CSV
// reader, the model YAML loader, the number-list parser, the numeric table and the spin-prior
// block. Each target may refuse its input only with its documented error, in one plain line;
// what it accepts is finite and ordered. ~1 s per target here; `scripts/fuzz --seconds N`.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "../fuzz_mutator.h"
#include "topspin/io/number_list.h"
#include "topspin/io/numeric_table.h"
#include "topspin/io/trajectory_csv.h"
#include "topspin/physics/model.h"
#include "topspin/physics/setup.h"
#include "topspin/tune/spin_prior.h"

using namespace topspin;

namespace {

std::string goodCsv() {
  std::string s = "# recorded\ntrajectory,t,x,y,z,spin_x,spin_y,spin_z,camera\n";
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 8; ++i)
      s += "s" + std::to_string(j) + "," + std::to_string(j + i / 150.0) + "," +
           std::to_string(1.2 - 0.03 * i) + ",0.1," + std::to_string(0.3 + 0.01 * i) +
           ",0,-100,5,left\n";
  return s;
}

}  // namespace

TEST(Fuzz, TrajectoryCsvReader) {
  const std::vector<std::string> corpus = {
      goodCsv(), "trajectory,t,x,y,z\n\"a,b\",0,1,2,0.3\n\"a,b\",0.1,1,2,0.3\n",
      "\xEF\xBB\xBFtrajectory,t,x,y,z\na,0,1,2,0.3\n", "trajectory,t,x,y,z\n"};
  const long n = fuzz::run("csv", corpus, [](const std::string& text) {
    for (bool strict : {false, true}) {
      io::CsvReadOptions o;
      o.strict = strict;
      o.min_samples = 2;
      io::InputFlaws flaws;
      try {
        const auto trs = io::parseTrajectoryCsv(text, "f.csv", o, &flaws);
        for (const auto& tr : trs) {
          ASSERT_GE(tr.size(), 2u);
          ASSERT_EQ(tr.t.size(), tr.p.size());
          ASSERT_FALSE(tr.id.empty());
          for (size_t i = 0; i < tr.size(); ++i) {
            ASSERT_TRUE(std::isfinite(tr.t[i]) && tr.p[i].allFinite());
            ASSERT_LE(tr.p[i].cwiseAbs().maxCoeff(), 20.0);
            if (i) {
            ASSERT_GT(tr.t[i], tr.t[i - 1]);
          }
          }
          ASSERT_TRUE(tr.spin.allFinite());
        }
        if (strict) {
          ASSERT_EQ(flaws.dropped_samples, 0u);
        }
        for (const auto& f : flaws.items) {
          ASSERT_TRUE(fuzz::oneLine(f.text())) << f.text();
          ASSERT_LT(f.text().size(), 1200u);
        }
      } catch (const io::CsvError& e) {
        ASSERT_TRUE(fuzz::oneLine(e.what())) << e.what();
        ASSERT_LT(std::string(e.what()).size(), 1500u);
      }
    }
  });
  EXPECT_GT(n, 10);  // it ran (the figures: docs/results/hostile_files.md)
}

TEST(Fuzz, ModelYamlLoader) {
  std::vector<std::string> corpus;
  for (const auto& name : physics::presetNames()) corpus.push_back(physics::modelToYaml(physics::preset(name)));
  corpus.push_back("base: chen2010\nflight:\n  k_d: 0.13\n  wind: [1, 0, 0]\n");
  corpus.push_back("rebound:\n  kind: zhang_linear\n  b1: [0.5, 0.1]\n");
  const long n = fuzz::run("model_yaml", corpus, [](const std::string& text) {
    try {
      const physics::Model m = physics::modelFromYaml(text, "m.yaml");
      ASSERT_EQ(physics::validate(m), "");
    } catch (const physics::ModelError& e) {
      ASSERT_TRUE(fuzz::oneLine(e.what())) << e.what();
      ASSERT_LT(std::string(e.what()).size(), 1500u);
    }
  });
  EXPECT_GT(n, 10);  // it ran (the figures: docs/results/hostile_files.md)
}

TEST(Fuzz, SetupYamlLoader) {
  // The lab's setup file (physics/setup.h, issue 14): a valid setup or one line naming the
  // file, line and field; never a non-finite size.
  std::vector<std::string> corpus;
  for (const auto& name : physics::setupPresetNames())
    corpus.push_back(physics::setupToYaml(physics::setupPreset(name)));
  corpus.push_back("table:\n  length: 2.5\n  width: 1.4\nnet:\n  present: false\n");
  const long n = fuzz::run("setup_yaml", corpus, [](const std::string& text) {
    try {
      const physics::Setup s = physics::setupFromYaml(text, "s.yaml");
      ASSERT_EQ(physics::validate(s), "");
      const physics::TableGeometry g = physics::applySetup(s);
      ASSERT_TRUE(std::isfinite(g.length) && std::isfinite(g.width) && std::isfinite(g.surface_z));
    } catch (const physics::SetupError& e) {
      ASSERT_TRUE(fuzz::oneLine(e.what())) << e.what();
      ASSERT_LT(std::string(e.what()).size(), 1500u);
    }
  });
  EXPECT_GT(n, 10);  // it ran (the figures: docs/results/hostile_files.md)
}

TEST(Fuzz, NumberListParser) {
  const long n = fuzz::run("number_list", {"0.0,0.5", "1e-1", "", "0.1,0.2,0.3,0.4"},
                           [](const std::string& text) {
    std::vector<double> v{1.0};
    const std::string e = io::parseNumberList(text, &v);
    if (e.empty()) {
      for (double x : v) ASSERT_TRUE(std::isfinite(x));
    } else {
      ASSERT_TRUE(v.empty());
      ASSERT_NE(e.find("is not a number"), std::string::npos);
    }
  });
  EXPECT_GT(n, 10);  // it ran (the figures: docs/results/hostile_files.md)
}

TEST(Fuzz, NumericTableReader) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("topspin_fuzz_table_" + std::to_string(::getpid()) + ".csv"))
                               .string();
  const long n = fuzz::run("numeric_table",
                           {"x,y,z,vx,vy,vz,t\n1.2,0,0.3,-5,0,1,0\n1.1,0.1,0.3,-6,0,1.5,1\n",
                            "# c\nx,y,z,vx,vy,vz\n1,2,3,4,5,6\n"},
                           [&](const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
    try {
      const io::NumericTable t = io::readNumericTable(path, {"x", "y", "z", "vx", "vy", "vz"});
      ASSERT_EQ(t.rows.size(), t.lines.size());
      for (const auto& row : t.rows) {
        ASSERT_EQ(row.size(), t.columns.size());
        for (const char* c : {"x", "y", "z", "vx", "vy", "vz"})
          ASSERT_TRUE(std::isfinite(row[static_cast<size_t>(t.column(c))]));
      }
    } catch (const io::CsvError& e) {
      ASSERT_TRUE(fuzz::oneLine(e.what())) << e.what();
    }
  });
  std::filesystem::remove(path);
  EXPECT_GT(n, 10);  // it ran (the figures: docs/results/hostile_files.md)
}

TEST(Fuzz, SpinPriorBlock) {
  const long n = fuzz::run(
      "spin_prior",
      {"spin_prior:\n  flights: 12\n  mean: [0, -100, 5]\n  covariance: [100, 0, 0, 0, 100, 0, 0, 0, 100]\n",
       physics::modelToYaml(physics::preset("topspin"))},
      [](const std::string& text) {
        tune::SpinPrior p;
        try {
          if (tune::readSpinPrior(text, "m.yaml", &p)) {
            ASSERT_TRUE(p.mean.allFinite());
            ASSERT_TRUE(p.covariance.allFinite());
          }
        } catch (const std::runtime_error& e) {
          ASSERT_TRUE(fuzz::oneLine(e.what())) << e.what();
        }
      });
  EXPECT_GT(n, 10);  // it ran (the figures: docs/results/hostile_files.md)
}
