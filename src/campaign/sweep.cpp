#include "campaign/sweep.hpp"

#include "core/error.hpp"

namespace dragdem::campaign {
int run_sweep(const std::filesystem::path&, const SweepOptions&) { throw Error("dragdem sweep: not implemented yet"); }
}  // namespace dragdem::campaign
