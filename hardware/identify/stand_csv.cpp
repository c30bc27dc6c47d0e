#include "hardware/identify/stand_csv.hpp"

#include "modules/core/bounded_file.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace agi::hardware {

namespace {

constexpr std::array<const char*, 5> kColumns{{"t", "command", "rotor_speed", "thrust", "torque"}};

// Header cell to one of kColumns' indices, or -1.
int columnOf(std::string cell) {
  const auto cut = cell.find_first_of("[(");
  if (cut != std::string::npos) cell.resize(cut);
  std::string s;
  for (const char c : cell) {
    if (!std::isspace(static_cast<unsigned char>(c))) s += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  auto is = [&](std::initializer_list<const char*> names) {
    return std::any_of(names.begin(), names.end(), [&](const char* n) { return s == n; });
  };
  if (is({"t", "time", "t_s", "timestamp"})) return 0;
  if (is({"command", "cmd", "throttle", "speed_command", "u"})) return 1;
  if (is({"rotor_speed", "speed", "omega", "w", "rad_s"})) return 2;
  if (is({"thrust", "force", "f"})) return 3;
  if (is({"torque", "moment", "q"})) return 4;
  return -1;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

std::string trimmed(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

[[noreturn]] void fail(const std::string& path, int line, const std::string& what) {
  throw std::runtime_error(path + ":" + std::to_string(line) + ": " + what);
}

}  // namespace

std::vector<StandSample> readStandCsv(const std::string& path) {
  // A FileReadError (a std::runtime_error) names the file: not regular, too large, or not readable.
  std::istringstream in(readBoundedFile(path, kConfigFileLimit, "the thrust-stand CSV"));
  std::string line;
  int line_no = 0;
  std::array<int, 5> index{{-1, -1, -1, -1, -1}};
  bool have_header = false;
  std::vector<StandSample> out;
  while (std::getline(in, line)) {
    ++line_no;
    if (line_no == 1) stripUtf8Bom(line);
    const std::string text = trimmed(line);
    if (text.empty() || text[0] == '#') continue;
    const std::vector<std::string> cells = split(text);
    if (!have_header) {
      for (std::size_t i = 0; i < cells.size(); ++i) {
        const int c = columnOf(cells[i]);
        if (c < 0) continue;
        if (index[static_cast<std::size_t>(c)] >= 0) {
          fail(path, line_no, "header has two columns for '" + std::string(kColumns[static_cast<std::size_t>(c)]) +
                                  "' (columns " + std::to_string(index[static_cast<std::size_t>(c)] + 1) + " and " +
                                  std::to_string(i + 1) + ")");
        }
        index[static_cast<std::size_t>(c)] = static_cast<int>(i);
      }
      for (std::size_t c = 0; c < kColumns.size(); ++c) {
        if (index[c] < 0) {
          fail(path, line_no, "header '" + text + "' has no column '" + kColumns[c] +
                                  "': expected the columns t [s], command, rotor_speed [rad/s], thrust [N], torque [N m]");
        }
      }
      have_header = true;
      continue;
    }
    std::array<double, 5> v{};
    for (std::size_t c = 0; c < kColumns.size(); ++c) {
      const std::size_t at = static_cast<std::size_t>(index[c]);
      if (at >= cells.size()) {
        fail(path, line_no, "column '" + std::string(kColumns[c]) + "' (column " + std::to_string(at + 1) +
                                ") is missing: the row has " + std::to_string(cells.size()) + " cells");
      }
      const std::string cell = trimmed(cells[at]);
      char* end = nullptr;
      v[c] = std::strtod(cell.c_str(), &end);
      if (cell.empty() || end != cell.c_str() + cell.size() || !std::isfinite(v[c])) {
        fail(path, line_no, "column '" + std::string(kColumns[c]) + "' (column " + std::to_string(at + 1) + ") = '" +
                                cell + "': expected a finite number");
      }
    }
    StandSample s{v[0], v[1], v[2], v[3], v[4]};
    if (!out.empty() && !(s.t > out.back().t)) {
      fail(path, line_no, "column 't' = '" + trimmed(cells[static_cast<std::size_t>(index[0])]) +
                              "': expected a time after the previous row's (strictly increasing)");
    }
    out.push_back(s);
  }
  if (!have_header) throw std::runtime_error(path + ": empty file: expected a header and rows");
  return out;
}

void writeStandCsv(const std::string& path, const std::vector<StandSample>& samples) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error(path + ": cannot write");
  std::fprintf(f, "t,command,rotor_speed,thrust,torque\n");
  for (const StandSample& s : samples) {
    std::fprintf(f, "%.4f,%.4f,%.2f,%.4f,%.6f\n", s.t, s.command, s.speed, s.thrust, s.torque);
  }
  if (std::fclose(f) != 0) throw std::runtime_error(path + ": write failed");
}

}  // namespace agi::hardware
