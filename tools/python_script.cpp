#include "tools/python_script.hpp"

#include <sys/wait.h>

#include <cstdio>
#include <cstring>
#include <filesystem>

namespace hcsl::tools {

namespace {
std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}
}  // namespace

bool run_python_script(const char* script, const std::vector<std::string>& args, std::string* why) {
  const char* python = "/usr/bin/python3";
  if (!std::filesystem::exists(python)) {
    *why = "/usr/bin/python3 not found (install python3 python3-matplotlib)";
    return false;
  }
  std::string command = std::string(python) + " -";
  for (const auto& a : args) command += " " + quoted(a);
  command += " 2>&1";
  FILE* pipe = popen(command.c_str(), "w");
  if (!pipe) {
    *why = std::string("cannot start python3: ") + std::strerror(errno);
    return false;
  }
  std::fputs(script, pipe);
  const int status = pclose(pipe);
  if (status != 0) {
    *why = "python3 exited with status " +
           std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : status) +
           " (is python3-matplotlib installed?)";
    return false;
  }
  return true;
}

}  // namespace hcsl::tools
