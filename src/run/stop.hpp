#pragma once
// Cooperative stopping: SIGINT / SIGTERM ask a run to finish its current
// step, write a checkpoint and flush its outputs; a second signal exits at
// once. The flag is process-wide because signals are.
namespace dragdem::run {

// Installs the SIGINT and SIGTERM handlers (idempotent).
void install_stop_handlers();
bool stop_requested();
void request_stop();   // what the handler does (also for tests)
void clear_stop();

}  // namespace dragdem::run
