#pragma once
// Set-up errors of ipc (no daemon, bad name, another RouDi, a bad RouDi configuration). Thrown only while
// setting up (constructing ports, starting RouDi), never from a method the real-time loop calls.
#include <stdexcept>
#include <string>

namespace agi::ipc {

class IpcError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace agi::ipc
