#pragma once
// A quiet drag run into `dir`, stopped (as on SIGINT) after engine step `stop`
// when given: what the scene tests that run whole drags share.
#include <cstdint>
#include <filesystem>
#include <optional>

#include "config/config.hpp"
#include "run/drag_run.hpp"

namespace dragdem::testing {

inline nlohmann::json run_to(const config::Config& c, const std::filesystem::path& dir,
                             std::optional<std::int64_t> stop = {}) {
  run::RunOptions o;
  o.output = dir;
  o.quiet = true;
  o.stop_at_step = stop;
  return run::run_drag(c, o);
}

}  // namespace dragdem::testing
