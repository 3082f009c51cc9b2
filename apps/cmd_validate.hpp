#pragma once
#include <CLI/CLI.hpp>
#include <string>

namespace trench::apps {

// `validate`: see validation/validate.hpp. Returns the exit status (0 when the report was written,
// whether or not the bar is met).
// bins > 0 overrides the plan's trench_replicates (validate --bins).
int run_validate(const std::string& plan_path, const std::string& out_dir, int workers, bool quick, int bins = 0);
void register_validate(CLI::App& app);

}  // namespace trench::apps
