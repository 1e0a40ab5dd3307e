#include "run/run_checks.hpp"

#include "config/time_step.hpp"
#include "core/error.hpp"
#include "fmt/format.h"
#include "run/bed.hpp"
#include "run/run_length.hpp"

namespace dragdem::run {

void check_drag_config(const config::Config& c) {
  if (!(c.intruder.velocity > 0))
    throw Error(fmt::format("{}: intruder.velocity = {}: a drag run needs a velocity > 0", c.source,
                            c.intruder.velocity));
  check_run_length(c, config::choose_time_step(c, c.intruder.velocity + c.time.impact_margin));
  // An exact outline the contact cannot resolve (too thin, corners too round) is refused before any pour.
  if (c.intruder.surface == body::SurfaceKind::Exact) (void)exact_outline_of(c);
}

void check_bed_matches(const scene::Intruder& intruder, const config::Config& c, const std::string& origin) {
  if (intruder.shape.id != "imported" && intruder.shape.id != shape_of(c).id)
    throw Error(fmt::format("bed '{}' was prepared for intruder {}, but intruder.shape = \"{}\"", origin,
                            intruder.shape.id, c.intruder.shape));
  if (intruder.surface != c.intruder.surface)
    throw Error(fmt::format("bed '{}' was prepared with intruder.surface = \"{}\", but this configuration asks for "
                            "\"{}\"; prepare a bed for it (leave bed.file out to use the cache)",
                            origin, body::surface_name(intruder.surface), body::surface_name(c.intruder.surface)));
  if (intruder.surface == body::SurfaceKind::Exact && intruder.corner_radius != c.intruder.corner_radius)
    throw Error(fmt::format("bed '{}' was settled around corners of radius {}, but intruder.corner_radius = {}",
                            origin, intruder.corner_radius, c.intruder.corner_radius));
}

}  // namespace dragdem::run
