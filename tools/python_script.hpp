// Runs an embedded Python script with /usr/bin/python3 (Debian's, with python3-matplotlib),
// the script text on stdin. Returns false (and the reason) when Python or a module is missing,
// so callers can skip optional plots with a clear warning instead of failing the command.
#pragma once

#include <string>
#include <vector>

namespace hcsl::tools {

bool run_python_script(const char* script, const std::vector<std::string>& args, std::string* why);

}  // namespace hcsl::tools
