#include "rt_tools/latency_stats.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "rt_tools/text_util.hpp"

namespace agi::rt {

using detail::formatFixed;
using detail::formatUs;

namespace {

// 1-based nearest rank of the p-th percentile among n samples (n > 0).
std::uint64_t nearestRank(std::uint64_t n, double p) {
  const double clamped = std::clamp(p, 0.0, 100.0);
  // The small epsilon keeps exact products (99.9 % of 1000 = 999) from rounding up to the next rank.
  const double r = std::ceil(clamped / 100.0 * static_cast<double>(n) - 1e-9);
  if (r < 1.0) return 1;
  if (r >= static_cast<double>(n)) return n;
  return static_cast<std::uint64_t>(r);
}

constexpr std::int64_t k100Us = 100 * kNsPerUs;
constexpr std::int64_t k1Ms = 1000 * kNsPerUs;

}  // namespace

// ---------------------------------------------------------------------------------------------------- LatencyStats

std::string LatencyStats::toText(const std::string& label) const {
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "%-12s n=%-9llu min=%10s p50=%10s p99=%10s p99.9=%10s max=%10s mean=%10s us  "
                ">=100us=%-6llu >=1ms=%-6llu%s",
                label.c_str(), static_cast<unsigned long long>(count), formatUs(min_ns).c_str(),
                formatUs(p50_ns).c_str(), formatUs(p99_ns).c_str(), formatUs(p999_ns).c_str(),
                formatUs(max_ns).c_str(), formatFixed(mean_ns / 1000.0, 3).c_str(),
                static_cast<unsigned long long>(over_100us), static_cast<unsigned long long>(over_1ms),
                exact ? "" : " (percentiles from 1 us bins)");
  std::string out = buf;
  if (!exact && beyond_histogram > 0) {
    out += " [";
    out += std::to_string(beyond_histogram);
    out += " beyond ";
    out += formatUs(histogram_limit_ns);
    out += " us: percentiles there are lower bounds]";
  }
  return out;
}

std::string LatencyStats::toJson() const {
  std::string out = "{\"count\":";
  out += std::to_string(count);
  out += ",\"min_us\":";
  out += formatUs(min_ns);
  out += ",\"p50_us\":";
  out += formatUs(p50_ns);
  out += ",\"p99_us\":";
  out += formatUs(p99_ns);
  out += ",\"p999_us\":";
  out += formatUs(p999_ns);
  out += ",\"max_us\":";
  out += formatUs(max_ns);
  out += ",\"mean_us\":";
  out += formatFixed(mean_ns / 1000.0, 3);
  out += ",\"over_100us\":";
  out += std::to_string(over_100us);
  out += ",\"over_1ms\":";
  out += std::to_string(over_1ms);
  out += ",\"beyond_histogram\":";
  out += std::to_string(beyond_histogram);
  out += ",\"exact\":";
  out += exact ? "true" : "false";
  out += '}';
  return out;
}

// ------------------------------------------------------------------------------------------------ LatencyHistogram

LatencyHistogram::LatencyHistogram(std::int64_t limit_us)
    : bins_(static_cast<std::size_t>(std::max<std::int64_t>(limit_us, 1)), 0) {}

void LatencyHistogram::add(std::int64_t ns) noexcept {
  ++total_;
  if (ns < 0) {
    ++bins_[0];
    return;
  }
  const std::uint64_t us = static_cast<std::uint64_t>(ns / kNsPerUs);
  if (us >= bins_.size()) {
    ++overflow_;
  } else {
    ++bins_[us];
  }
}

void LatencyHistogram::addToBin(std::int64_t us, std::uint64_t n) noexcept {
  total_ += n;
  if (us < 0) {
    bins_[0] += n;
  } else if (static_cast<std::uint64_t>(us) >= bins_.size()) {
    overflow_ += n;
  } else {
    bins_[static_cast<std::size_t>(us)] += n;
  }
}

void LatencyHistogram::clear() noexcept {
  std::fill(bins_.begin(), bins_.end(), 0);
  overflow_ = 0;
  total_ = 0;
}

std::int64_t LatencyHistogram::percentileNs(double p) const noexcept {
  if (total_ == 0) return 0;
  const std::uint64_t rank = nearestRank(total_, p);
  std::uint64_t cumulative = 0;
  for (std::size_t i = 0; i < bins_.size(); ++i) {
    cumulative += bins_[i];
    if (cumulative >= rank) return static_cast<std::int64_t>(i) * kNsPerUs;
  }
  return limitUs() * kNsPerUs;
}

std::uint64_t LatencyHistogram::countAtOrAbove(std::int64_t threshold_ns) const noexcept {
  if (threshold_ns <= 0) return total_;
  const std::int64_t first_bin = (threshold_ns + kNsPerUs - 1) / kNsPerUs;
  if (first_bin >= limitUs()) return overflow_;
  std::uint64_t n = overflow_;
  for (std::size_t i = static_cast<std::size_t>(first_bin); i < bins_.size(); ++i) n += bins_[i];
  return n;
}

// --------------------------------------------------------------------------------------------------- free functions

std::int64_t nearestRankPercentile(std::span<const std::int64_t> sorted, double p) noexcept {
  if (sorted.empty()) return 0;
  return sorted[nearestRank(sorted.size(), p) - 1];
}

LatencyStats summarizeHistogram(const LatencyHistogram& h, std::int64_t min_ns, std::int64_t max_ns,
                                double mean_ns) {
  LatencyStats s;
  s.count = h.total();
  s.histogram_limit_ns = h.limitUs() * kNsPerUs;
  s.exact = false;
  if (s.count == 0) return s;
  s.min_ns = min_ns;
  s.max_ns = max_ns;
  s.mean_ns = mean_ns;
  // A percentile read from a bin's lower edge can sit below the exact minimum by less than a bin: clamp, so that
  // min <= p50 <= ... <= max always holds in reports.
  auto clampToRange = [&](std::int64_t v) { return std::clamp(v, min_ns, std::max(min_ns, max_ns)); };
  s.p50_ns = clampToRange(h.percentileNs(50.0));
  s.p99_ns = clampToRange(h.percentileNs(99.0));
  s.p999_ns = clampToRange(h.percentileNs(99.9));
  s.over_100us = h.countAtOrAbove(k100Us);
  s.over_1ms = h.countAtOrAbove(k1Ms);
  s.beyond_histogram = h.overflow();
  return s;
}

bool writeHistogramCsv(const LatencyHistogram& h, const std::string& path, std::string& error) {
  std::ofstream out(path);
  if (!out) {
    error = "cannot open '";
    error += path;
    error += "' for writing";
    return false;
  }
  out << "lower_us,upper_us,count\n";
  for (std::size_t i = 0; i < h.binCount(); ++i) {
    if (h.bin(i) != 0) out << i << ',' << (i + 1) << ',' << h.bin(i) << '\n';
  }
  if (h.overflow() != 0) out << h.limitUs() << ",inf," << h.overflow() << '\n';
  out.flush();
  if (!out) {
    error = "error while writing '";
    error += path;
    error += "'";
    return false;
  }
  return true;
}

std::string asciiHistogram(const LatencyHistogram& h, const AsciiHistogramOptions& options) {
  // Effective edges: those inside the histogram's range; the last bucket starts at the last of them (or the limit).
  std::vector<std::int64_t> edges{0};
  for (const std::int64_t e : options.edges_us) {
    if (e > edges.back() && e < h.limitUs()) edges.push_back(e);
  }
  const bool limit_is_edge = options.edges_us.empty() || options.edges_us.back() >= h.limitUs();
  if (limit_is_edge) edges.push_back(h.limitUs());

  std::vector<std::uint64_t> counts(edges.size(), 0);
  for (std::size_t i = 0; i < h.binCount(); ++i) {
    const auto us = static_cast<std::int64_t>(i);
    const auto it = std::upper_bound(edges.begin(), edges.end(), us);
    counts[static_cast<std::size_t>(it - edges.begin()) - 1] += h.bin(i);
  }
  counts.back() += h.overflow();

  auto label = [](std::int64_t us) {
    if (us >= 1000 && us % 1000 == 0) return std::to_string(us / 1000) + "ms";
    return std::to_string(us) + "us";
  };
  std::vector<std::string> labels;
  std::size_t label_width = 0;
  for (std::size_t b = 0; b < edges.size(); ++b) {
    std::string l;
    if (b + 1 < edges.size()) {
      l = label(edges[b]);
      l += '-';
      l += label(edges[b + 1]);
    } else {
      l = ">=";
      l += label(edges[b]);
    }
    label_width = std::max(label_width, l.size());
    labels.push_back(std::move(l));
  }

  const std::uint64_t max_count = *std::max_element(counts.begin(), counts.end());
  const double log_max = std::log10(1.0 + static_cast<double>(max_count));
  const int width = std::max(options.bar_width, 1);
  std::ostringstream os;
  if (!options.title.empty()) os << options.title << '\n';
  for (std::size_t b = 0; b < edges.size(); ++b) {
    int bar = 0;
    if (counts[b] > 0 && log_max > 0.0) {
      // At least one mark for a non-empty bucket: a single stall must stay visible.
      bar = std::max(1, static_cast<int>(std::lround(std::log10(1.0 + static_cast<double>(counts[b])) / log_max *
                                                     width)));
    }
    const double pct = h.total() ? 100.0 * static_cast<double>(counts[b]) / static_cast<double>(h.total()) : 0.0;
    os << "  " << labels[b] << std::string(label_width - labels[b].size(), ' ') << " |" << std::string(bar, '#')
       << std::string(width - bar, ' ') << "| " << counts[b] << " (" << formatFixed(pct, 3) << "%)\n";
  }
  os << "  (bar length ~ log10(1 + count); " << h.total() << " samples)\n";
  return os.str();
}

// -------------------------------------------------------------------------------------------------- LatencyRecorder

LatencyRecorder::LatencyRecorder(std::size_t capacity, std::int64_t histogram_limit_us)
    : samples_(capacity, 0), histogram_(histogram_limit_us) {}

void LatencyRecorder::record(std::int64_t ns) noexcept {
  if (count_ < samples_.size()) samples_[static_cast<std::size_t>(count_)] = ns;
  if (count_ == 0) {
    min_ns_ = ns;
    max_ns_ = ns;
  } else {
    min_ns_ = std::min(min_ns_, ns);
    max_ns_ = std::max(max_ns_, ns);
  }
  ++count_;
  sum_ns_ += static_cast<long double>(ns);
  histogram_.add(ns);
}

void LatencyRecorder::reset() noexcept {
  count_ = 0;
  min_ns_ = 0;
  max_ns_ = 0;
  sum_ns_ = 0.0L;
  histogram_.clear();
}

std::span<const std::int64_t> LatencyRecorder::samples() const noexcept {
  const std::size_t n = count_ < samples_.size() ? static_cast<std::size_t>(count_) : samples_.size();
  return {samples_.data(), n};
}

LatencyStats LatencyRecorder::summarize() const {
  const double mean = count_ ? static_cast<double>(sum_ns_ / static_cast<long double>(count_)) : 0.0;
  if (count_ == 0 || droppedSamples() > 0) return summarizeHistogram(histogram_, min_ns_, max_ns_, mean);

  std::vector<std::int64_t> sorted(samples().begin(), samples().end());
  std::sort(sorted.begin(), sorted.end());
  LatencyStats s;
  s.count = count_;
  s.exact = true;
  s.histogram_limit_ns = histogram_.limitUs() * kNsPerUs;
  s.min_ns = sorted.front();
  s.max_ns = sorted.back();
  s.mean_ns = mean;
  s.p50_ns = nearestRankPercentile(sorted, 50.0);
  s.p99_ns = nearestRankPercentile(sorted, 99.0);
  s.p999_ns = nearestRankPercentile(sorted, 99.9);
  const auto at_or_above = [&](std::int64_t t) {
    return static_cast<std::uint64_t>(sorted.end() - std::lower_bound(sorted.begin(), sorted.end(), t));
  };
  s.over_100us = at_or_above(k100Us);
  s.over_1ms = at_or_above(k1Ms);
  s.beyond_histogram = histogram_.overflow();
  return s;
}

bool LatencyRecorder::writeSamplesCsv(const std::string& path, std::string& error) const {
  std::ofstream out(path);
  if (!out) {
    error = "cannot open '";
    error += path;
    error += "' for writing";
    return false;
  }
  out << "index,latency_ns\n";
  const auto s = samples();
  for (std::size_t i = 0; i < s.size(); ++i) out << i << ',' << s[i] << '\n';
  out.flush();
  if (!out) {
    error = "error while writing '";
    error += path;
    error += "'";
    return false;
  }
  return true;
}

}  // namespace agi::rt
