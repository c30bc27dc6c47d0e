#include "modules/references/trajectory_csv.hpp"

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include "modules/core/bounded_file.hpp"
#include "modules/core/params.hpp"
#include "modules/references/flatness.hpp"

namespace agi {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream is(line);
  while (std::getline(is, cell, ',')) cells.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') cells.emplace_back();  // a trailing comma is an (empty) cell
  return cells;
}

/// Derivative of samples y over times t: 3-point formula on a non-uniform grid, one-sided at the ends.
template <class V>
std::vector<V> differentiate(const std::vector<double>& t, const std::vector<V>& y) {
  const std::size_t n = y.size();
  std::vector<V> d(n, V::Zero());
  if (n < 2) return d;
  d[0] = (y[1] - y[0]) / (t[1] - t[0]);
  d[n - 1] = (y[n - 1] - y[n - 2]) / (t[n - 1] - t[n - 2]);
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double hm = t[i] - t[i - 1], hp = t[i + 1] - t[i];
    d[i] = (hm * hm * y[i + 1] - hp * hp * y[i - 1] + (hp * hp - hm * hm) * y[i]) / (hm * hp * (hm + hp));
  }
  return d;
}

enum Group : int { kP, kQ, kV, kW, kA, kAlpha, kU, kJ, kS, kGroups };
struct GroupInfo {
  const char* name;
  std::vector<std::string> columns;
};
const std::array<GroupInfo, kGroups>& groups() {
  static const std::array<GroupInfo, kGroups> g{{
      {"p", {"p_x", "p_y", "p_z"}},
      {"q", {"q_w", "q_x", "q_y", "q_z"}},
      {"v", {"v_x", "v_y", "v_z"}},
      {"w", {"w_x", "w_y", "w_z"}},
      {"a_lin", {"a_lin_x", "a_lin_y", "a_lin_z"}},
      {"a_rot", {"a_rot_x", "a_rot_y", "a_rot_z"}},
      {"u", {"u_1", "u_2", "u_3", "u_4"}},
      {"jerk", {"jerk_x", "jerk_y", "jerk_z"}},
      {"snap", {"snap_x", "snap_y", "snap_z"}},
  }};
  return g;
}

}  // namespace

const std::vector<std::string>& trajectoryCsvColumns() {
  static const std::vector<std::string> columns = [] {
    std::vector<std::string> c{"t"};
    for (const auto& g : groups()) c.insert(c.end(), g.columns.begin(), g.columns.end());
    return c;
  }();
  return columns;
}

TrajectoryTable readTrajectoryCsv(const std::string& path) {
  std::istringstream in;
  try {
    in.str(readBoundedFile(path, kConfigFileLimit, "the trajectory file"));
  } catch (const FileReadError& e) {
    throw ConfigError(e.what());
  }
  return readTrajectoryCsv(in, path);
}

TrajectoryTable readTrajectoryCsv(std::istream& in, const std::string& name) {
  TrajectoryTable table;
  std::string line;
  std::size_t line_no = 0;
  // Header: the first non-empty line.
  std::vector<std::string> header;
  while (header.empty() && std::getline(in, line)) {
    ++line_no;
    if (line_no == 1) stripUtf8Bom(line);
    if (!trim(line).empty()) header = split(line);
  }
  if (header.empty()) throw ConfigError(name + ": empty file: expected a header line naming the columns");
  const std::size_t header_line = line_no;
  std::map<std::string, std::size_t> index;
  for (std::size_t c = 0; c < header.size(); ++c) {
    const std::string& col = header[c];
    bool known = false;
    for (const auto& k : trajectoryCsvColumns()) known = known || k == col;
    if (!known) {
      table.warnings.push_back(name + ":" + std::to_string(header_line) + ": column " + std::to_string(c + 1) +
                               " '" + col + "' is not a trajectory column: ignored");
      continue;
    }
    if (index.count(col) != 0)
      throw ConfigError(name + ":" + std::to_string(header_line) + ": column " + std::to_string(c + 1) + " '" + col +
                        "': expected each column once (also column " + std::to_string(index[col] + 1) + ")");
    index[col] = c;
  }
  if (index.count("t") == 0)
    throw ConfigError(name + ":" + std::to_string(header_line) + ": missing column 't': expected a time column [s]");
  std::array<bool, kGroups> present{};
  for (int g = 0; g < kGroups; ++g) {
    const auto& cols = groups()[static_cast<std::size_t>(g)].columns;
    std::size_t found = 0;
    for (const auto& c : cols) found += index.count(c);
    if (found != 0 && found != cols.size()) {
      for (const auto& c : cols) {
        if (index.count(c) == 0)
          throw ConfigError(name + ":" + std::to_string(header_line) + ": missing column '" + c +
                            "': expected all or none of the '" + groups()[static_cast<std::size_t>(g)].name +
                            "' columns");
      }
    }
    present[static_cast<std::size_t>(g)] = found == cols.size();
  }
  if (!present[kP])
    throw ConfigError(name + ":" + std::to_string(header_line) +
                      ": missing columns 'p_x', 'p_y', 'p_z': expected the position [m]");

  // Rows.
  std::vector<double> values(header.size());
  auto cell = [&](const std::string& col) { return values[index.at(col)]; };
  auto vec3 = [&](int g) {
    const auto& c = groups()[static_cast<std::size_t>(g)].columns;
    return Vector3(cell(c[0]), cell(c[1]), cell(c[2]));
  };
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty()) continue;
    const std::vector<std::string> cells = split(line);
    const std::string where = name + ":" + std::to_string(line_no);
    if (cells.size() != header.size())
      throw ConfigError(where + ": expected " + std::to_string(header.size()) + " cells as in the header, got " +
                        std::to_string(cells.size()));
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (c >= header.size() || index.count(header[c]) == 0) continue;  // ignored column
      const char* begin = cells[c].c_str();
      char* end = nullptr;
      errno = 0;
      const double x = std::strtod(begin, &end);
      if (cells[c].empty() || end != begin + cells[c].size() || !std::isfinite(x) || errno == ERANGE)
        throw ConfigError(where + ": column " + std::to_string(c + 1) + " '" + header[c] + "' = '" + cells[c] +
                          "': expected a finite number");
      values[c] = x;
    }
    TrajectoryRow row;
    row.t = cell("t");
    if (!table.rows.empty() && !(row.t > table.rows.back().t)) {
      std::ostringstream os;
      os.precision(std::numeric_limits<double>::max_digits10);
      os << where << ": column " << index.at("t") + 1 << " 't' = '" << cells[index.at("t")]
         << "': expected a time greater than the previous row's (" << table.rows.back().t << ")";
      throw ConfigError(os.str());
    }
    row.p = vec3(kP);
    // The flight area: a reference 1e300 m away is finite but no flight (it flew and "completed" with RMSE inf).
    for (int k = 0; k < 3; ++k) {
      if (std::abs(row.p(k)) > kMaxReferenceDistance) {
        const std::string col = groups()[static_cast<std::size_t>(kP)].columns[static_cast<std::size_t>(k)];
        throw ConfigError(where + ": column " + std::to_string(index.at(col) + 1) + " '" + col + "' = '" +
                          cells[index.at(col)] + "': expected a position within +-" +
                          std::to_string(static_cast<int>(kMaxReferenceDistance)) + " m of the origin (the flight area)");
      }
    }
    if (present[kQ]) {
      Quaternion q(cell("q_w"), cell("q_x"), cell("q_y"), cell("q_z"));
      if (q.norm() < 1e-6)
        throw ConfigError(where + ": column " + std::to_string(index.at("q_w") + 1) +
                          " 'q_w': expected a non-zero quaternion (q_w, q_x, q_y, q_z)");
      // Printed files round the quaternion; exact unit quaternions are kept bit for bit.
      if (std::abs(q.norm() - 1.0) > 1e-12) q.normalize();
      row.q = q;
    }
    if (present[kV]) row.v = vec3(kV);
    if (present[kW]) row.w = vec3(kW);
    if (present[kA]) row.a = vec3(kA);
    if (present[kAlpha]) row.alpha = vec3(kAlpha);
    if (present[kU]) row.u = Vector4(cell("u_1"), cell("u_2"), cell("u_3"), cell("u_4"));
    if (present[kJ]) row.j = vec3(kJ);
    if (present[kS]) row.s = vec3(kS);
    table.rows.push_back(row);
  }
  if (table.rows.empty())
    throw ConfigError(name + ":" + std::to_string(line_no + 1) + ": expected at least one data row after the header");

  // Derivations of the missing groups, in dependency order.
  auto& rows = table.rows;
  std::vector<double> t;
  for (const auto& r : rows) t.push_back(r.t);
  auto derive = [&](Vector3 TrajectoryRow::*from, Vector3 TrajectoryRow::*to, const char* what, const char* source) {
    std::vector<Vector3> y;
    for (const auto& r : rows) y.push_back(r.*from);
    const auto d = differentiate(t, y);
    for (std::size_t i = 0; i < rows.size(); ++i) rows[i].*to = d[i];
    table.warnings.push_back(name + ": no '" + std::string(what) + "' columns: derived by finite differences of '" +
                             source + "'");
  };
  if (!present[kV]) derive(&TrajectoryRow::p, &TrajectoryRow::v, "v", "p");
  if (!present[kA]) derive(&TrajectoryRow::v, &TrajectoryRow::a, "a_lin", "v");
  if (!present[kJ]) derive(&TrajectoryRow::a, &TrajectoryRow::j, "jerk", "a_lin");
  if (!present[kS]) derive(&TrajectoryRow::j, &TrajectoryRow::s, "snap", "jerk");
  if (!present[kQ]) {
    for (auto& r : rows) {
      const FlatAttitude att = flatAttitude(r.a, r.j, r.s, 0.0, 0.0, 0.0);
      r.q = att.q;
      if (!present[kW]) r.w = att.w;
      if (!present[kAlpha]) r.alpha = att.alpha;
    }
    table.warnings.push_back(name + ": no 'q' columns: attitude derived by flatness from a_lin, jerk, snap "
                                    "(heading 0)");
  } else if (!present[kW]) {
    // Body rates from consecutive attitudes: q_{i+1} = q_i exp(w dt).
    std::vector<Vector3> w(rows.size(), Vector3::Zero());
    for (std::size_t i = 0; i + 1 < rows.size(); ++i)
      w[i] = quatLog(rows[i].q.conjugate() * rows[i + 1].q) / (t[i + 1] - t[i]);
    if (rows.size() > 1) w.back() = w[rows.size() - 2];
    for (std::size_t i = 0; i < rows.size(); ++i) rows[i].w = w[i];
    table.warnings.push_back(name + ": no 'w' columns: body rates derived from consecutive attitudes");
  }
  if (present[kQ] && !present[kAlpha]) derive(&TrajectoryRow::w, &TrajectoryRow::alpha, "a_rot", "w");
  if (!present[kU])
    table.warnings.push_back(name + ": no 'u' columns: rotor thrusts left zero (the reference recomputes them)");
  return table;
}

void writeTrajectoryCsv(std::ostream& out, const std::vector<TrajectoryRow>& rows) {
  const auto& cols = trajectoryCsvColumns();
  for (std::size_t i = 0; i < cols.size(); ++i) out << (i ? "," : "") << cols[i];
  out << '\n';
  out.precision(std::numeric_limits<double>::max_digits10);
  for (const auto& r : rows) {
    const double v[] = {r.t,       r.p.x(),     r.p.y(),     r.p.z(),     r.q.w(),   r.q.x(),   r.q.y(),  r.q.z(),
                        r.v.x(),   r.v.y(),     r.v.z(),     r.w.x(),     r.w.y(),   r.w.z(),   r.a.x(),  r.a.y(),
                        r.a.z(),   r.alpha.x(), r.alpha.y(), r.alpha.z(), r.u(0),    r.u(1),    r.u(2),   r.u(3),
                        r.j.x(),   r.j.y(),     r.j.z(),     r.s.x(),     r.s.y(),   r.s.z()};
    for (std::size_t i = 0; i < std::size(v); ++i) out << (i ? "," : "") << v[i];
    out << '\n';
  }
}

void writeTrajectoryCsv(const std::string& path, const std::vector<TrajectoryRow>& rows) {
  std::ofstream out(path);
  if (!out) throw ConfigError(path + ": cannot open the file for writing");
  writeTrajectoryCsv(out, rows);
  if (!out) throw ConfigError(path + ": write failed");
}

}  // namespace agi
