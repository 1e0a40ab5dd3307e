#include "io/output_guard.hpp"

#include <fmt/format.h>

#include "core/error.hpp"

namespace dragdem::io {
namespace fs = std::filesystem;

bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  return !a.empty() && !b.empty() && fs::equivalent(a, b, ec) && !ec;
}

void check_output(const fs::path& output, const std::vector<fs::path>& inputs, bool force,
                  const std::string& force_hint) {
  for (const auto& in : inputs)
    if (same_file(output, in))
      throw Error(fmt::format("'{}' is this command's input ('{}'): refusing to write onto it; choose another output",
                              output.string(), in.string()));
  std::error_code ec;
  // symlink_status: a dangling link is there too, and would be replaced.
  if (!force && fs::exists(fs::symlink_status(output, ec)))
    throw Error(fmt::format("'{}' exists: refusing to replace it; choose another output, remove it, or pass {}",
                            output.string(), force_hint));
}

}  // namespace dragdem::io
