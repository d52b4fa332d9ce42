#pragma once
// The subcommands of `sandbridge`. Each takes the arguments after its name and returns the exit
// code: 0 success, 1 a failed run or verification, 2 bad input or usage.

#include <string>
#include <vector>

namespace sandbridge::apps {

using Arguments = std::vector<std::string>;

int run_command(const Arguments& args);
int params_command(const Arguments& args);
int verify_command(const Arguments& args);
int bench_command(const Arguments& args);
int calibrate_command(const Arguments& args);
int study_command(const Arguments& args);

/// The parameter reference as markdown: every parameter with type and allowed values, default,
/// units and meaning (`sandbridge params`, committed as cases/parameters.md).
std::string parameter_reference_markdown();

std::string version_string();

}  // namespace sandbridge::apps
