#pragma once
#include <CLI/CLI.hpp>
#include <string>

namespace trench::apps {
// Exit status set by the subcommand callbacks (main returns it).
int& exit_code();
void register_scene(CLI::App& app);
// Runs a scene case file (or the embedded demo when path is empty) into out_dir; returns 0 on success.
int run_scene(const std::string& case_path, const std::string& case_text, const std::string& out_dir, int threads_override);
}  // namespace trench::apps
