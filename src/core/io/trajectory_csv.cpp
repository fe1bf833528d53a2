#include "topspin/io/trajectory_csv.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace topspin {
namespace io {

namespace {

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  for (auto& s : out) {
    const size_t a = s.find_first_not_of(" \t");
    const size_t b = s.find_last_not_of(" \t");
    s = a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
  }
  return out;
}

bool parseNumber(const std::string& s, double* out) {
  if (s.empty()) return false;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size()) return false;
  if (!std::isfinite(v)) return false;
  *out = v;
  return true;
}

}  // namespace

std::vector<Trajectory> parseTrajectoryCsv(const std::string& text, const std::string& source,
                                           const CsvReadOptions& options,
                                           std::vector<std::string>* warnings) {
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  std::map<std::string, int> col;
  bool header = false;
  std::vector<Trajectory> out;
  std::set<std::string> finished;  // ids whose rows have ended (contiguity check)
  auto where = [&](int n) { return source + ":" + std::to_string(n) + ": "; };
  auto bad_row = [&](const std::string& why) {
    if (!options.skip_bad_rows) throw CsvError(where(lineno) + why);
    if (warnings) warnings->push_back(where(lineno) + why + " (row skipped)");
  };
  while (std::getline(in, line)) {
    ++lineno;
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const auto fields = splitCsv(line);
    if (!header) {
      for (size_t i = 0; i < fields.size(); ++i) {
        if (col.count(fields[i]))
          throw CsvError(where(lineno) + "column '" + fields[i] + "' appears twice");
        col[fields[i]] = static_cast<int>(i);
      }
      for (const char* req : {"trajectory", "t", "x", "y", "z"})
        if (!col.count(req))
          throw CsvError(where(lineno) + "header lacks the required column '" + req +
                         "' (need trajectory,t,x,y,z)");
      const int nspin = col.count("spin_x") + col.count("spin_y") + col.count("spin_z");
      if (nspin != 0 && nspin != 3)
        throw CsvError(where(lineno) + "spin columns must come as spin_x,spin_y,spin_z");
      header = true;
      continue;
    }
    if (fields.size() != col.size()) {
      bad_row("has " + std::to_string(fields.size()) + " fields, the header has " +
              std::to_string(col.size()));
      continue;
    }
    const std::string& id = fields[col["trajectory"]];
    if (id.empty()) {
      bad_row("empty trajectory id");
      continue;
    }
    double t, x, y, z;
    bool ok = true;
    std::string which;
    for (auto kv : {std::make_pair("t", &t), std::make_pair("x", &x), std::make_pair("y", &y),
                    std::make_pair("z", &z)}) {
      if (!parseNumber(fields[col[kv.first]], kv.second)) {
        ok = false;
        which = kv.first;
        break;
      }
    }
    if (!ok) {
      bad_row("column '" + which + "' is not a finite number ('" + fields[col[which]] + "')");
      continue;
    }
    Eigen::Vector3d spin = Eigen::Vector3d::Zero();
    const bool has_spin = col.count("spin_x") > 0;
    if (has_spin) {
      const char* names[] = {"spin_x", "spin_y", "spin_z"};
      for (int i = 0; i < 3 && ok; ++i) {
        if (!parseNumber(fields[col[names[i]]], &spin[i])) {
          ok = false;
          which = names[i];
        }
      }
      if (!ok) {
        bad_row("column '" + which + "' is not a finite number");
        continue;
      }
    }
    if (out.empty() || out.back().id != id) {
      if (finished.count(id)) {
        bad_row("rows of trajectory '" + id + "' are not contiguous");
        continue;
      }
      if (!out.empty()) finished.insert(out.back().id);
      Trajectory tr;
      tr.id = id;
      tr.has_spin = has_spin;
      tr.spin = spin;
      out.push_back(tr);
    }
    Trajectory& tr = out.back();
    if (!tr.t.empty() && t <= tr.t.back()) {
      bad_row(std::string("time ") + (t == tr.t.back() ? "duplicated" : "goes backwards") +
              " in trajectory '" + id + "' (t = " + fields[col["t"]] + ")");
      continue;
    }
    tr.t.push_back(t);
    tr.p.emplace_back(x, y, z);
  }
  if (!header) throw CsvError(source + ":1: no header row (need trajectory,t,x,y,z)");
  // Drop trajectories left empty by skipped rows.
  std::vector<Trajectory> kept;
  for (auto& tr : out)
    if (!tr.t.empty()) kept.push_back(std::move(tr));
  return kept;
}

std::vector<Trajectory> readTrajectoryCsv(const std::string& path, const CsvReadOptions& options,
                                          std::vector<std::string>* warnings) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CsvError(path + ":0: cannot open the file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseTrajectoryCsv(ss.str(), path, options, warnings);
}

void writeFileAtomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp-topspin";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + path);
    out << text;
    if (!out.good()) throw std::runtime_error("error while writing " + path);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot move the output into place at " + path);
  }
}

void writeTrajectoryCsv(const std::string& path, const std::vector<Trajectory>& trajectories,
                        const std::string& protect) {
  if (!protect.empty() && path == protect)
    throw std::runtime_error("refusing to overwrite the input file " + path);
  bool spin = false;
  for (const auto& tr : trajectories) spin = spin || tr.has_spin;
  std::ostringstream os;
  os.precision(9);
  os << "trajectory,t,x,y,z" << (spin ? ",spin_x,spin_y,spin_z" : "") << "\n";
  for (const auto& tr : trajectories) {
    for (size_t i = 0; i < tr.size(); ++i) {
      os << tr.id << ',' << tr.t[i] << ',' << tr.p[i].x() << ',' << tr.p[i].y() << ','
         << tr.p[i].z();
      if (spin) os << ',' << tr.spin.x() << ',' << tr.spin.y() << ',' << tr.spin.z();
      os << '\n';
    }
  }
  writeFileAtomic(path, os.str());
}

}  // namespace io
}  // namespace topspin
