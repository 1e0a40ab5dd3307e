#pragma once
// The one rule every command that writes a file follows (issue 34, defect 4):
//  - it never writes onto one of its own inputs (a configuration, a data
//    file, a bed), whatever --force says: that would destroy what it reads;
//  - it replaces an existing output only when asked (--force, or force=True
//    in Python).
// Checked before any work, so a refusal costs nothing and changes nothing.
#include <filesystem>
#include <string>
#include <vector>

namespace dragdem::io {

// Throws Error when `output` is one of `inputs` (the same file, through any
// path or link), or exists and `force` is false. `force_hint` is how the
// caller asks for replacing (e.g. "--force"), named in the message.
void check_output(const std::filesystem::path& output, const std::vector<std::filesystem::path>& inputs, bool force,
                  const std::string& force_hint);

// True when `a` and `b` name the same existing file.
bool same_file(const std::filesystem::path& a, const std::filesystem::path& b);

}  // namespace dragdem::io
