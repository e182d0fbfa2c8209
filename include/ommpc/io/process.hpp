#pragma once
/// \file process.hpp
/// Starting a helper program (the figure scripts) without a shell.
#include <string>
#include <vector>

namespace ommpc::io {

/// Runs `argv[0]` (an absolute path) with the arguments `argv` and waits for it. The arguments
/// are passed as they are, through posix_spawn: no shell sees them, so a file name can never
/// run as a command. Returns the program's exit status (128 + signal number when a signal ended
/// it). IoError when the program cannot be started.
int runProcess(const std::vector<std::string>& argv);

}  // namespace ommpc::io
