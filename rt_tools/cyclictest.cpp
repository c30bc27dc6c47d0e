#include "rt_tools/cyclictest.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <sstream>
#include <thread>

#include "rt_tools/text_util.hpp"

namespace agi::rt {

using detail::concat;
using detail::readFile;
using detail::trim;

namespace {

bool allDigits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

std::vector<std::string> splitWs(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream is(s);
  std::string t;
  while (is >> t) out.push_back(t);
  return out;
}

// Integers after "key:" on a "# key: v1 v2 ..." line; false when one is not a number.
bool valuesAfter(const std::string& line, const std::string& key, std::vector<double>& out) {
  out.clear();
  for (const std::string& t : splitWs(line.substr(key.size()))) {
    try {
      std::size_t used = 0;
      const double v = std::stod(t, &used);
      if (used != t.size()) return false;
      out.push_back(v);
    } catch (const std::exception&) {
      return false;
    }
  }
  return true;
}

std::string withStderr(std::string message, const std::string& stderr_text) {
  const std::string e = trim(stderr_text);
  if (!e.empty()) {
    message += "; its stderr: ";
    message += e;
  }
  return message;
}

}  // namespace

// ------------------------------------------------------------------------------------------------------ the parser

LatencyStats CyclictestHistogram::stats() const {
  return summarizeHistogram(histogram, min_us * kNsPerUs, max_us * kNsPerUs, avg_us * static_cast<double>(kNsPerUs));
}

bool parseCyclictestHistogram(const std::string& text, CyclictestHistogram& out, std::string& error) {
  struct Row {
    std::int64_t bin;
    std::uint64_t count;
  };
  std::vector<Row> rows;
  int columns = -1;
  std::vector<double> totals, mins, avgs, maxs, overflows, values;
  std::vector<std::uint64_t> cycles;
  std::uint64_t not_listed = 0;

  std::istringstream is(text);
  std::string line;
  int line_no = 0;
  while (std::getline(is, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty()) continue;
    if (t[0] == '#') {
      if (t.rfind("# Total:", 0) == 0) {
        if (!valuesAfter(t, "# Total:", totals)) totals.clear();
      } else if (t.rfind("# Min Latencies:", 0) == 0) {
        valuesAfter(t, "# Min Latencies:", mins);
      } else if (t.rfind("# Avg Latencies:", 0) == 0) {
        valuesAfter(t, "# Avg Latencies:", avgs);
      } else if (t.rfind("# Max Latencies:", 0) == 0) {
        valuesAfter(t, "# Max Latencies:", maxs);
      } else if (t.rfind("# Histogram Overflows:", 0) == 0) {
        valuesAfter(t, "# Histogram Overflows:", overflows);
      } else if (t.rfind("# Thread ", 0) == 0) {
        // "# Thread 0: 00431 00439 # 00880 others"
        const std::size_t colon = t.find(':');
        if (colon == std::string::npos) continue;
        const auto toks = splitWs(t.substr(colon + 1));
        for (std::size_t i = 0; i < toks.size(); ++i) {
          if (toks[i] == "#") {
            if (i + 1 < toks.size() && allDigits(toks[i + 1])) not_listed += std::stoull(toks[i + 1]);
            break;
          }
          if (allDigits(toks[i])) cycles.push_back(std::stoull(toks[i]));
        }
      }
      continue;
    }
    // A histogram row is digits only: "000042 000130 [more threads]". Anything else (stdout's "T: 0 ..." summary,
    // -v's "0: 12: 34") is not a row.
    const auto toks = splitWs(t);
    if (toks.size() < 2 || !std::all_of(toks.begin(), toks.end(), allDigits)) continue;
    const int cols = static_cast<int>(toks.size()) - 1;
    if (columns >= 0 && cols != columns) {
      error = "line ";
      error += std::to_string(line_no);
      error += ": ";
      error += std::to_string(cols);
      error += " count columns, earlier rows had ";
      error += std::to_string(columns);
      return false;
    }
    columns = cols;
    Row r{};
    try {
      r.bin = std::stoll(toks[0]);
      r.count = 0;
      for (std::size_t i = 1; i < toks.size(); ++i) r.count += std::stoull(toks[i]);
    } catch (const std::exception&) {
      error = "line ";
      error += std::to_string(line_no);
      error += ": number out of range";
      return false;
    }
    rows.push_back(r);
  }
  if (rows.empty()) {
    error = "no histogram rows (was cyclictest run with -h<limit_us>?)";
    return false;
  }

  std::int64_t max_bin = 0;
  std::uint64_t in_range = 0;
  for (const Row& r : rows) {
    max_bin = std::max(max_bin, r.bin);
    in_range += r.count;
  }
  CyclictestHistogram h;
  // cyclictest prints every bin from 0 to limit - 1, so the last row gives the limit.
  h.histogram = LatencyHistogram(max_bin + 1);
  for (const Row& r : rows) h.histogram.addToBin(r.bin, r.count);
  h.threads = columns;
  h.in_range = in_range;
  std::uint64_t overflow_total = 0;
  for (const double v : overflows) overflow_total += static_cast<std::uint64_t>(v);
  h.overflows = overflow_total;
  h.histogram.addOverflow(overflow_total);
  if (!totals.empty()) {
    std::uint64_t total = 0;
    for (const double v : totals) total += static_cast<std::uint64_t>(v);
    if (total != in_range) {
      error = "histogram does not add up: its rows hold ";
      error += std::to_string(in_range);
      error += " samples, '# Total' says ";
      error += std::to_string(total);
      return false;
    }
  }

  // Extremes and mean from cyclictest's own lines when present (exact to the microsecond, the maximum even when
  // it overflowed), else from the bins.
  const std::uint64_t count = in_range + overflow_total;
  if (!mins.empty() && count > 0) {
    h.min_us = static_cast<std::int64_t>(*std::min_element(mins.begin(), mins.end()));
  } else {
    for (std::size_t i = 0; i < h.histogram.binCount(); ++i) {
      if (h.histogram.bin(i) != 0) {
        h.min_us = static_cast<std::int64_t>(i);
        break;
      }
    }
  }
  if (!maxs.empty() && count > 0) {
    h.max_us = static_cast<std::int64_t>(*std::max_element(maxs.begin(), maxs.end()));
  } else if (overflow_total > 0) {
    h.max_us = h.histogram.limitUs();
  } else {
    for (std::size_t i = h.histogram.binCount(); i-- > 0;) {
      if (h.histogram.bin(i) != 0) {
        h.max_us = static_cast<std::int64_t>(i);
        break;
      }
    }
  }
  if (!avgs.empty() && count > 0) {
    // Weight each thread's average by its samples when the per-thread counts are known.
    if (avgs.size() == totals.size() && avgs.size() == overflows.size()) {
      double sum = 0.0;
      for (std::size_t i = 0; i < avgs.size(); ++i) sum += avgs[i] * (totals[i] + overflows[i]);
      h.avg_us = sum / static_cast<double>(count);
    } else {
      double sum = 0.0;
      for (const double a : avgs) sum += a;
      h.avg_us = sum / static_cast<double>(avgs.size());
    }
  } else if (in_range > 0) {
    double sum = 0.0;
    for (std::size_t i = 0; i < h.histogram.binCount(); ++i) sum += static_cast<double>(i) * h.histogram.bin(i);
    h.avg_us = sum / static_cast<double>(in_range);
  }
  h.overflow_cycles = std::move(cycles);
  h.overflow_cycles_not_listed = not_listed;
  out = std::move(h);
  return true;
}

// ------------------------------------------------------------------------------------------------------ the runner

std::vector<std::string> cyclictestArgv(const CyclictestOptions& o, const std::string& histfile) {
  std::vector<std::string> a{o.executable};
  if (o.mlockall) a.push_back("-m");
  a.push_back("-q");
  a.push_back("-t1");
  if (o.cpu >= 0) a.push_back(concat({"-a", std::to_string(o.cpu)}));
  a.push_back(concat({"-p", std::to_string(o.priority)}));
  a.push_back(concat({"-i", std::to_string(o.period_us)}));
  a.push_back(concat({"-D", std::to_string(std::max(o.duration_s, 1)), "s"}));
  a.push_back(concat({"-h", std::to_string(o.histogram_limit_us)}));
  a.push_back(concat({"--histfile=", histfile}));
  for (const std::string& e : o.extra_args) a.push_back(e);
  return a;
}

std::string joinCommand(const std::vector<std::string>& argv) {
  std::string s;
  for (const std::string& a : argv) {
    if (!s.empty()) s += ' ';
    s += a;
  }
  return s;
}

std::string cyclictestVersion(const std::string& executable) {
  TempDir dir("agi_cyclictest");
  if (dir.path().empty()) return "";
  ChildProcess child;
  std::string error;
  const std::string out = dir.file("help.txt");
  if (!child.start({executable, "--help"}, out, out, error)) return "";
  if (!child.waitFor(10.0)) {
    child.terminate();
    return "";
  }
  std::string text;
  if (!readFile(out, text)) return "";
  // First line: "cyclictest V 2.40".
  const std::string first = text.substr(0, text.find('\n'));
  const std::size_t v = first.find(" V ");
  if (v == std::string::npos) return "";
  return trim(first.substr(v + 3));
}

CyclictestResult runCyclictest(const CyclictestOptions& options) {
  CyclictestResult result;
  const std::string exe = findExecutable(options.executable);
  if (exe.empty()) {
    result.error = options.executable;
    result.error += " not found in PATH: install rt-tests (apt-get install rt-tests)";
    return result;
  }
  if (options.period_us <= 0 || options.duration_s < 1 || options.histogram_limit_us < 1 ||
      options.priority < 0 || options.priority > 99) {
    result.error = "bad cyclictest options: period_us > 0, duration_s >= 1, histogram_limit_us >= 1 and "
                   "priority in [0, 99] expected";
    return result;
  }
  TempDir dir("agi_cyclictest");
  if (dir.path().empty()) {
    result.error = dir.error();
    return result;
  }
  result.version = cyclictestVersion(exe);
  const std::string histfile = dir.file("histogram.txt");
  const std::string out_file = dir.file("stdout.txt");
  const std::string err_file = dir.file("stderr.txt");
  result.argv = cyclictestArgv(options, histfile);

  ChildProcess child;
  std::string error;
  if (!child.start(result.argv, out_file, err_file, error)) {
    result.error = error;
    if (error.find("not found") != std::string::npos) result.error += " (install rt-tests)";
    return result;
  }
  const bool finished = child.waitFor(static_cast<double>(options.duration_s) + options.timeout_margin_s);
  if (!finished) child.terminate();
  readFile(err_file, result.stderr_text);
  if (!finished) {
    const std::string limit = std::to_string(options.duration_s + static_cast<int>(options.timeout_margin_s));
    result.error = withStderr(concat({"cyclictest did not finish within ", limit, " s and was stopped"}),
                              result.stderr_text);
    return result;
  }
  if (child.termSignal() != 0 || child.exitCode() != 0) {
    std::string m = "cyclictest failed (";
    m += child.exitDescription();
    m += "): ";
    m += joinCommand(result.argv);
    result.error = withStderr(m, result.stderr_text);
    return result;
  }
  std::string text;
  if (!readFile(histfile, text)) {
    // cyclictest 2.40 prints its usage and exits 0 on an unknown option: the missing file is the only sign.
    result.error = withStderr(concat({"cyclictest wrote no histogram (", child.exitDescription(), "): ",
                                      joinCommand(result.argv)}),
                              result.stderr_text);
    return result;
  }
  std::string parse_error;
  if (!parseCyclictestHistogram(text, result.histogram, parse_error)) {
    result.error = withStderr(concat({"cannot read cyclictest's histogram: ", parse_error}), result.stderr_text);
    return result;
  }
  result.stats = result.histogram.stats();
  result.ok = true;
  return result;
}

// ------------------------------------------------------------------------------------------------------ stress-ng

bool StressLoad::start(const StressOptions& options, std::string& error) {
  stop();
  const std::string exe = findExecutable(options.executable);
  if (exe.empty()) {
    error = options.executable;
    error += " not found in PATH: install stress-ng (apt-get install stress-ng)";
    return false;
  }
  dir_ = std::make_unique<TempDir>("agi_stress");
  if (dir_->path().empty()) {
    error = dir_->error();
    return false;
  }
  argv_ = {options.executable, "--cpu", std::to_string(std::max(options.cpu_workers, 0)), "--timeout",
           std::to_string(std::max(options.timeout_s, 1)) + "s"};
  if (!options.taskset.empty()) {
    argv_.push_back("--taskset");
    argv_.push_back(options.taskset);
  }
  if (!child_.start(argv_, dir_->file("stdout.txt"), dir_->file("stderr.txt"), error)) {
    if (error.find("not found") != std::string::npos) error += " (install stress-ng)";
    return false;
  }
  // Bad options or an unusable taskset make stress-ng exit at once: look again after a moment.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  if (!child_.running()) {
    error = withStderr(concat({"stress-ng stopped right after its start (", child_.exitDescription(), "): ",
                               joinCommand(argv_)}),
                       stderrText());
    return false;
  }
  return true;
}

void StressLoad::stop() { child_.terminate(3.0); }

std::string StressLoad::stderrText() const {
  if (!dir_ || dir_->path().empty()) return "";
  std::string text;
  readFile(dir_->file("stderr.txt"), text);
  return text;
}

}  // namespace agi::rt
