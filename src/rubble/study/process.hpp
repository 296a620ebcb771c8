#pragma once
/// \file
/// Child processes of the rubble program for studies and calibrations: each run of a
/// scenario is `rubble run ...` in its own process, so runs are independent, deterministic
/// and can be stopped (SIGTERM: checkpoint and exit 130) and resumed one by one.
#include <sys/types.h>

#include <string>
#include <vector>

namespace rubble::study {

/// Starts `exe args...` with stdout and stderr appended to `log` (the log gets the command
/// line first) and stdin from /dev/null. Returns the child's pid; throws std::runtime_error
/// when the log cannot be opened or fork fails.
pid_t launch(const std::string& exe, const std::vector<std::string>& args, const std::string& log);

/// The whole content of a file (empty when it cannot be read): run records, summaries.
std::string read_text(const std::string& path);

/// Exit status of a finished child from waitpid's status: its exit code, or 128 + signal.
int exit_code(int wait_status);

} // namespace rubble::study
