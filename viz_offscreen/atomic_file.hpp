#pragma once
// Outputs are written to a temporary name in the same folder and renamed into place when
// complete (DESIGN.md §6), so readers never see a half-written file.
#include <filesystem>
#include <functional>
#include <string>

namespace viz::detail {

/// A unique temporary name beside `target` (same folder, so rename is atomic).
std::filesystem::path temp_name_for(const std::filesystem::path& target);

/// Creates target's folder if needed, calls write(tmp) and renames tmp onto target. If write
/// throws, the temporary file is removed and the exception propagates.
void write_atomically(const std::filesystem::path& target,
                      const std::function<void(const std::filesystem::path& tmp)>& write);

/// Writes `text` atomically.
void write_text_atomically(const std::filesystem::path& target, const std::string& text);

}  // namespace viz::detail
