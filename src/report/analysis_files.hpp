#pragma once
// What `dragdem analyze` does, in pieces that `dragdem reproduce` reuses
// (defined in report.cpp). Internal to the report layer.
#include <filesystem>
#include <string>
#include <vector>

#include "report/campaign_data.hpp"
#include "report/tables.hpp"

namespace dragdem::report {

// load_campaign, refusing a database without a done case (dragdem::Error).
Campaign load_campaign_checked(const std::filesystem::path& db);

// Writes report.md and every CSV table of `dragdem analyze` into out_dir
// (created if needed); returns report.md's text.
std::string write_analysis_files(const Campaign& c, const Analysis& a, const std::filesystem::path& out_dir);

// A Markdown table ('|' in cells escaped), as report.md's.
std::string markdown_table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows);

}  // namespace dragdem::report
