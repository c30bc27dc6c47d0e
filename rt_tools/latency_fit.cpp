#include "rt_tools/latency_fit.hpp"

#include "modules/core/bounded_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace agi {

namespace {

double signalOf(double force, LagShape shape) {
  return shape == LagShape::kThrust ? force : std::sqrt(std::max(force, 0.0));
}

double forceOf(double y, LagShape shape) { return shape == LagShape::kThrust ? y : y * y; }

struct Problem {
  std::vector<double> s;  ///< t - t0 [s]
  std::vector<double> y;  ///< signal
};

struct Eval {
  double sse{std::numeric_limits<double>::infinity()};
  double y0{0.0};
  double y1{0.0};
};

// y ~ y0 (1 - g) + y1 g with g = 1 - exp(-(s - d)/tau) for s > d, else 0: linear least squares in (y0, y1).
Eval evaluate(const Problem& p, double d, double tau) {
  double a00 = 0.0, a01 = 0.0, a11 = 0.0, b0 = 0.0, b1 = 0.0;
  const std::size_t n = p.s.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double g = p.s[i] > d ? 1.0 - std::exp(-(p.s[i] - d) / tau) : 0.0;
    const double h = 1.0 - g;
    a00 += h * h;
    a01 += h * g;
    a11 += g * g;
    b0 += h * p.y[i];
    b1 += g * p.y[i];
  }
  Eval e;
  const double det = a00 * a11 - a01 * a01;
  if (!(std::abs(det) > 1e-12 * (a00 * a11 + 1e-300))) return e;
  e.y0 = (b0 * a11 - b1 * a01) / det;
  e.y1 = (a00 * b1 - a01 * b0) / det;
  double sse = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double g = p.s[i] > d ? 1.0 - std::exp(-(p.s[i] - d) / tau) : 0.0;
    const double r = p.y[i] - (e.y0 + (e.y1 - e.y0) * g);
    sse += r * r;
  }
  e.sse = sse;
  return e;
}

}  // namespace

double LatencyFit::force0() const { return forceOf(y0, shape); }
double LatencyFit::force1() const { return forceOf(y1, shape); }

double stepTime(const std::vector<StepSample>& samples) {
  if (samples.size() < 2) throw std::invalid_argument("latency fit: fewer than 2 samples");
  const double c0 = samples.front().command;
  const double half = 0.5 * (samples.back().command - c0);
  if (!(std::abs(half) > 0.0)) throw std::invalid_argument("latency fit: the command never steps");
  for (const StepSample& s : samples)
    if (std::abs(s.command - c0) > std::abs(half)) return s.t;
  throw std::invalid_argument("latency fit: the command never steps");
}

LatencyFit fitLatency(const std::vector<StepSample>& samples, LagShape shape, double tau_min, double tau_max) {
  if (!(tau_min > 0.0 && tau_max > tau_min)) throw std::invalid_argument("latency fit: need 0 < tau_min < tau_max");
  const double t0 = stepTime(samples);
  Problem p;
  p.s.reserve(samples.size());
  p.y.reserve(samples.size());
  std::vector<double> grid;
  std::size_t before = 0;
  for (const StepSample& s : samples) {
    p.s.push_back(s.t - t0);
    p.y.push_back(signalOf(s.force, shape));
    if (s.t < t0) ++before;
  }
  const std::size_t after = samples.size() - before;
  if (before == 0 || after < 10)
    throw std::invalid_argument("latency fit: need samples before the step and at least 10 after it");
  const double span = p.s.back();
  grid.push_back(0.0);
  for (double s : p.s)
    if (s > 0.0 && s <= 0.5 * span) grid.push_back(s);

  LatencyFit best;
  best.t0 = t0;
  best.shape = shape;
  double best_sse = std::numeric_limits<double>::infinity();
  const double lo0 = std::log(tau_min), hi0 = std::log(tau_max);
  const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
  for (double d : grid) {
    // Golden-section search on log tau (the SSE is unimodal in tau for a step response with d fixed).
    double lo = lo0, hi = hi0;
    double x1 = hi - phi * (hi - lo), x2 = lo + phi * (hi - lo);
    double f1 = evaluate(p, d, std::exp(x1)).sse, f2 = evaluate(p, d, std::exp(x2)).sse;
    while (hi - lo > 1e-5) {
      if (f1 < f2) {
        hi = x2;
        x2 = x1;
        f2 = f1;
        x1 = hi - phi * (hi - lo);
        f1 = evaluate(p, d, std::exp(x1)).sse;
      } else {
        lo = x1;
        x1 = x2;
        f1 = f2;
        x2 = lo + phi * (hi - lo);
        f2 = evaluate(p, d, std::exp(x2)).sse;
      }
    }
    const double tau = std::exp(0.5 * (lo + hi));
    const Eval e = evaluate(p, d, tau);
    if (e.sse < best_sse) {
      best_sse = e.sse;
      best.dead_time = d;
      best.tau = tau;
      best.y0 = e.y0;
      best.y1 = e.y1;
    }
  }
  best.rms = std::sqrt(best_sse / static_cast<double>(samples.size()));
  return best;
}

std::vector<StepSample> readLoadCellCsv(const std::string& path) {
  // A FileReadError (a std::runtime_error) names the file: not regular, too large, or not readable.
  std::istringstream in(readBoundedFile(path, kConfigFileLimit, "the load-cell CSV"));
  std::string line;
  int number = 0;
  auto fail = [&](const std::string& what) {
    std::string msg = path;
    msg += ":";
    msg += std::to_string(number);
    msg += ": ";
    msg += what;
    throw std::runtime_error(msg);
  };
  const bool have_line = static_cast<bool>(std::getline(in, line));
  stripUtf8Bom(line);
  if (!have_line) {
    number = 1;
    fail("empty file, expected a header 't,command,force'");
  }
  ++number;
  {
    std::stringstream hs(line);
    std::string cell;
    int cells = 0;
    bool numeric = true;
    while (std::getline(hs, cell, ',')) {
      ++cells;
      char* end = nullptr;
      std::strtod(cell.c_str(), &end);
      if (end == cell.c_str()) numeric = false;
    }
    if (cells != 3 || numeric) fail("expected a header of 3 columns: t [s], command [N], force [N]");
  }
  std::vector<StepSample> out;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::stringstream ls(line);
    std::string cell;
    double v[3];
    int k = 0;
    while (std::getline(ls, cell, ',')) {
      if (k == 3) fail("more than 3 columns");
      char* end = nullptr;
      v[k] = std::strtod(cell.c_str(), &end);
      while (end && (*end == ' ' || *end == '\t')) ++end;
      if (end == cell.c_str() || (end && *end != '\0') || !std::isfinite(v[k])) {
        std::string msg = "not a finite number: '";
        msg += cell;
        msg += "'";
        fail(msg);
      }
      ++k;
    }
    if (k != 3) fail("expected 3 columns: t, command, force");
    if (!out.empty() && !(v[0] > out.back().t)) fail("t not strictly increasing");
    out.push_back({v[0], v[1], v[2]});
  }
  if (out.empty()) fail("no data rows");
  return out;
}

}  // namespace agi
