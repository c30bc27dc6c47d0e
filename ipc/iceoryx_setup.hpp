#pragma once
// Process-wide iceoryx settings, applied once before the first runtime or RouDi of a process (internal to ipc).
//
// Error handler. iceoryx reports errors through a process-wide handler with three levels. Debian's 2.0.3 is built
// with assertions on, so its default handler aborts on SEVERE as well as FATAL; SEVERE includes recoverable ones:
// a loan() larger than every mempool (MEPOO__MEMPOOL_GETCHUNK_CHUNK_IS_TOO_LARGE, verified: the process aborted
// where loan() could have returned its error). Ours logs SEVERE and MODERATE errors on stderr, counts them, and
// lets iceoryx return the error to its caller (what an iceoryx release build does); FATAL still aborts.
//
// Log level: AGI_IOX_LOG_LEVEL = off|fatal|error|warn|info|debug|verbose (default warn; iceoryx's own default for
// an application is verbose).
#include <cstdint>

namespace agi::ipc::detail {

/// Installs the handler and sets the log level (idempotent, thread-safe).
void prepareIceoryx();

/// SEVERE and MODERATE iceoryx errors reported in this process since it started.
std::uint64_t iceoryxErrorCount();

}  // namespace agi::ipc::detail
