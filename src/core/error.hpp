#pragma once
// The one exception type of the library. Library code never ends the process:
// it throws, and the command line turns the message into an exit code.
#include <stdexcept>
#include <cstdint>
#include <string>
#include <vector>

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
  explicit SimulationError(const std::string& what, std::vector<std::uint32_t> particles = {})
      : Error(what), particles_(std::move(particles)) {}
  // Stable ids of the particles involved, if any.
  const std::vector<std::uint32_t>& particles() const { return particles_; }

 private:
  std::vector<std::uint32_t> particles_;
};

}  // namespace dragdem
