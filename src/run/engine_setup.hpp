#pragma once
// From a configuration and a state to a running engine, and back: the
// engine's parameters, the guards' bounds, an engine that continues a
// checkpoint exactly, and a checkpoint of an engine. Shared by the bed's
// preparation, the drag run, the LAMMPS export and the benchmark.
#include <memory>
#include <string>

#include "config/config.hpp"
#include "engine/engine.hpp"
#include "io/checkpoint.hpp"
#include "nlohmann/json.hpp"

namespace dragdem::run {

// The engine parameters a configuration asks for, with this dt and box width.
engine::EngineParams engine_params(const config::Config& c, double dt, double width);
// An engine that continues a checkpoint exactly (see Engine::resume).
std::unique_ptr<engine::Engine> engine_from(io::Checkpoint ck, const engine::EngineParams& p);
// The engine's whole state with this metadata.
io::Checkpoint checkpoint_of(const engine::Engine& e, nlohmann::json meta);

// The top of the highest disk.
double top_of(const Particles& ps);
// The ceiling guard of a drag at speed v under gravity g: room above the bed
// for grains thrown up by a fast intruder.
double ceiling_for(const Particles& ps, double v, double g);

// OpenMP threads: > 0 sets them, 0 leaves the default (all cores).
void set_threads(int threads);
// Prints a progress or warning line to stderr unless quiet.
void say(bool quiet, const std::string& s);

}  // namespace dragdem::run
