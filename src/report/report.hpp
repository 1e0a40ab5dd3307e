#pragma once
// What a campaign found: the paper's tables and fits (dragdem analyze), its
// figures (dragdem plot), snapshots of a run (dragdem snapshot).
#include <filesystem>
#include <string>
#include <vector>

namespace dragdem::report {

// Reads the campaign database, prints the tables and writes them (Markdown
// and CSV) into out_dir. Returns the process exit code.
int analyze(const std::filesystem::path& db, const std::filesystem::path& out_dir);
// Writes the figures (PNG and PDF) into out_dir. Returns the exit code.
int plot(const std::filesystem::path& db, const std::filesystem::path& out_dir);

}  // namespace dragdem::report
