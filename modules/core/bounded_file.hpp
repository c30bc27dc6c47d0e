#pragma once
// Whole-file reads with a size limit, for every file a user hands us (configurations, CSVs, traces, input logs).
// A path may name anything: /dev/zero never ends, a FIFO blocks its reader until someone writes, a directory
// "reads" as an error deep inside a parser, and a huge file costs gigabytes before its first error. So the file
// is opened without blocking, must be a regular file, and is refused when larger than the limit before any byte
// is read; the read itself stops at the limit too (a file that grows meanwhile, or a /proc file that reports 0).
// Set-up code only.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace agi {

/// YAML configuration files. The largest we ship is 6 kB. yaml-cpp is the cost: measured here, 16 MiB of a flow
/// list of short numbers takes 25 s and 3.9 GB before any check of ours can run; 1 MiB about 1.5 s and 0.25 GB.
inline constexpr std::uint64_t kYamlFileLimit = std::uint64_t{1} << 20;
/// Other configuration files, read line by line: trajectory, thrust-stand and load-cell CSVs, Betaflight settings.
/// The 30-column trajectory CSV takes about 590 bytes a row (measured on `agi plan --csv`): 64 MiB holds 100 s at
/// 1 kHz with room to spare; read line by line, it costs well under a second.
inline constexpr std::uint64_t kConfigFileLimit = std::uint64_t{64} << 20;
/// Rows `agi plan --csv` writes at most: 100,000 of about 590 bytes stay within kConfigFileLimit.
inline constexpr std::size_t kMaxPlanRows = 100'000;
/// Recorded flights: execution traces and input logs. The mission timeout's bound (1200 s) at 1 kHz is about
/// 0.9 GB of input log (a tick record is 720 bytes) and less of trace; the reader holds the whole file in memory.
inline constexpr std::uint64_t kLogFileLimit = std::uint64_t{2} << 30;

/// Why a file could not be read: the message names the file, what it was read as and what was expected.
class FileReadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The whole content of `path`. `what` says what the file is read as ("the configuration file", "the trace file")
/// for messages: "<path>: cannot open <what>: <reason>", "<path>: <what> is a FIFO: expected a regular file",
/// "<path>: <what> has N bytes: expected at most L bytes (1 MiB)". Throws FileReadError.
std::string readBoundedFile(const std::string& path, std::uint64_t limit, const std::string& what);

/// True (and the mark removed) when `line` starts with a UTF-8 byte-order mark: spreadsheets save CSVs with one,
/// and left in place it becomes part of the first column's name ("missing column 't'").
bool stripUtf8Bom(std::string& line);

}  // namespace agi
