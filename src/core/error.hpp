#pragma once
// The one exception type of the library. Library code never ends the process:
// it throws, and the command line turns the message into an exit code.
#include <stdexcept>
#include <string>

namespace dragdem {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A simulation that went wrong while running (overlap too large, NaN, a grain
// leaving the box). Distinct from Error so a caller can keep the last good
// checkpoint and report advice.
class SimulationError : public Error {
 public:
  using Error::Error;
};

}  // namespace dragdem
