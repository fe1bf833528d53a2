// The layers (docs/design/contracts.md section 2, docs/design/architecture.md "Layout"):
// - the core is plain C++17: no ROS header anywhere under include/topspin or src/core;
// - the core's areas are ordered: a file of one area includes only areas of a lower rank
//   (kRanks below, the same table as architecture.md's), so every arrow runs one way (no
//   cycle such as physics -> rebound -> physics) and a new area must take its place here.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace fs = std::filesystem;

namespace {

/// Area -> rank: an area may include areas of a strictly lower rank (and itself).
const std::map<std::string, int> kRanks = {
    {"io", 0},                                  // files, numbers, stamps
    {"physics", 1},                             // flight and rebound laws, table, propagator
    {"estimation", 2}, {"vision", 2},           // filters and fits; cameras and detection
    {"pantilt", 3}, {"planning", 3},            // head tracking; the return stroke
    {"sim", 4},                                 // simulated scenes and sensors
    {"audit", 5},                               // the model audit (on simulated worlds)
    {"tune", 6},                                // fitting the model to recorded flights
    {"eval", 7},                                // scoring predictions, filters, playback
    {"ros", 8},                                 // converters and parameters (include/topspin/ros)
};

/// The area of a file under include/topspin/<area>/ or src/core/<area>/ (src/ros: "ros").
std::string areaOf(const fs::path& root, const fs::path& file) {
  const std::string rel = fs::relative(file, root).generic_string();
  for (const std::string top : {"include/topspin/", "src/core/"})
    if (rel.rfind(top, 0) == 0) return rel.substr(top.size(), rel.find('/', top.size()) - top.size());
  if (rel.rfind("src/ros/", 0) == 0) return "ros";
  return "";
}

/// "file:line: what" for every include that runs against the order (or names an area that is
/// not in kRanks) in the core and ros layers under `root`.
std::vector<std::string> orderViolations(const fs::path& root) {
  static const std::regex inc(R"(^\s*#\s*include\s*"topspin/([a-z_]+)/)");
  std::vector<std::string> out;
  for (const fs::path& dir : {root / "include" / "topspin", root / "src" / "core", root / "src" / "ros"}) {
    if (!fs::exists(dir)) continue;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
      if (!e.is_regular_file()) continue;
      const std::string area = areaOf(root, e.path());
      const std::string where = fs::relative(e.path(), root).generic_string();
      if (!kRanks.count(area)) {
        out.push_back(where + ": area '" + area + "' has no rank in test_layering's kRanks");
        continue;
      }
      std::ifstream in(e.path());
      std::string line;
      int n = 0;
      std::smatch m;
      while (std::getline(in, line)) {
        ++n;
        if (!std::regex_search(line, m, inc) || m[1] == area) continue;
        const auto to = kRanks.find(m[1]);
        if (to == kRanks.end())
          out.push_back(where + ":" + std::to_string(n) + ": includes area '" + m[1].str() +
                        "', which has no rank");
        else if (to->second >= kRanks.at(area))
          out.push_back(where + ":" + std::to_string(n) + ": " + area + " (rank " +
                        std::to_string(kRanks.at(area)) + ") includes " + m[1].str() + " (rank " +
                        std::to_string(to->second) + "): " + line);
      }
    }
  }
  return out;
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

}  // namespace

TEST(Layering, CoreHasNoRosHeader) {
  const fs::path root(TOPSPIN_SOURCE_DIR);
  const std::regex ros_include(
      R"(#\s*include\s*[<"](ros/|nodelet/|pluginlib/|tf2_ros/|tf2/|rosbag/|sensor_msgs/|)"
      R"(geometry_msgs/|std_msgs/|visualization_msgs/|topspin/[A-Z]|cv_bridge/|image_transport/|)"
      R"(message_filters/|dynamic_reconfigure/|diagnostic_updater/))");
  size_t files = 0;
  for (const fs::path& dir : {root / "include" / "topspin", root / "src" / "core"}) {
    ASSERT_TRUE(fs::exists(dir)) << dir;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
      if (!e.is_regular_file()) continue;
      if (dir.filename() == "topspin" && e.path().parent_path().filename() == "ros") continue;
      std::ifstream in(e.path());
      std::string line;
      int n = 0;
      while (std::getline(in, line)) {
        ++n;
        EXPECT_FALSE(std::regex_search(line, ros_include)) << e.path() << ":" << n << ": " << line;
      }
      ++files;
    }
  }
  EXPECT_GT(files, 5u);
}

TEST(Layering, CoreAreasIncludeOnlyLowerRanks) {
  for (const std::string& v : orderViolations(TOPSPIN_SOURCE_DIR)) ADD_FAILURE() << v;
}

TEST(Layering, ABackwardArrowOrAnUnrankedAreaIsReported) {
  const fs::path tmp = fs::temp_directory_path() / ("topspin_layering_" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  write(tmp / "include/topspin/io/a.h", "#include <vector>\n");
  write(tmp / "include/topspin/physics/b.h", "#include \"topspin/io/a.h\"\n#include \"topspin/physics/c.h\"\n");
  write(tmp / "src/core/estimation/d.cpp", "#include \"topspin/physics/b.h\"\n");
  EXPECT_TRUE(orderViolations(tmp).empty()) << "downward arrows and the same area are fine";
  // physics -> estimation runs back up; estimation -> vision is a sideways arrow (same rank).
  write(tmp / "src/core/physics/e.cpp", "#include \"topspin/estimation/x.h\"\n");
  write(tmp / "src/core/estimation/f.cpp", "  #  include \"topspin/vision/y.h\"\n");
  write(tmp / "include/topspin/newarea/g.h", "\n");
  const std::vector<std::string> v = orderViolations(tmp);
  fs::remove_all(tmp);
  ASSERT_EQ(v.size(), 3u);
  std::string all;
  for (const std::string& s : v) all += s + "\n";
  EXPECT_NE(all.find("src/core/physics/e.cpp:1: physics (rank 1) includes estimation (rank 2)"),
            std::string::npos) << all;
  EXPECT_NE(all.find("src/core/estimation/f.cpp:1: estimation (rank 2) includes vision (rank 2)"),
            std::string::npos) << all;
  EXPECT_NE(all.find("area 'newarea' has no rank"), std::string::npos) << all;
}

TEST(Layering, TheArchitectureDocumentShowsTheSameOrder) {
  // docs/design/architecture.md: a table "| rank | area | ... |" with one row per area.
  std::ifstream in(std::string(TOPSPIN_SOURCE_DIR) + "/docs/design/architecture.md");
  ASSERT_TRUE(in.good());
  std::map<std::string, int> doc;
  std::string line;
  bool in_table = false;
  const std::regex row(R"(^\|\s*(\d+)\s*\|\s*`([a-z_]+)`)");
  std::smatch m;
  while (std::getline(in, line)) {
    if (line.rfind("| rank | area |", 0) == 0) in_table = true;
    else if (in_table && line.rfind("|", 0) != 0) in_table = false;
    else if (in_table && std::regex_search(line, m, row)) doc[m[2]] = std::stoi(m[1]);
  }
  EXPECT_EQ(doc, kRanks) << "the rank table of docs/design/architecture.md and kRanks differ";
}
