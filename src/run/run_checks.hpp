#pragma once
// The checks a drag makes before it starts, in one place for every way to
// start one (`dragdem run`, Python's dragdem.run and Engine.from_config;
// issue 34, defect 8): what the command line refuses, Python refuses with the
// same message.
#include <string>

#include "config/config.hpp"
#include "io/checkpoint.hpp"
#include "scene/scene.hpp"

namespace dragdem::run {

// A velocity > 0, a run length check_run_length accepts and, for an exact
// surface, an outline the contact can resolve; before any bed is poured or
// anything is written. Error names the file and the key.
void check_drag_config(const config::Config& c);

// The bed `origin` (its checked intruder) against the configuration: the
// shape, the surface kind and an exact surface's corner radius it was
// prepared for. Error names the bed and the key.
void check_bed_matches(const scene::Intruder& intruder, const config::Config& c, const std::string& origin);

}  // namespace dragdem::run
