#include "report/report.hpp"

#include "core/error.hpp"

namespace dragdem::report {
int analyze(const std::filesystem::path&, const std::filesystem::path&) { throw Error("dragdem analyze: not implemented yet"); }
int plot(const std::filesystem::path&, const std::filesystem::path&) { throw Error("dragdem plot: not implemented yet"); }
}  // namespace dragdem::report
