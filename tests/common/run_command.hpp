#pragma once
// Runs a shell command line and keeps its exit status and its output (stdout and stderr), for
// the tests that drive the micromacro program itself.
#include <array>
#include <cstdio>
#include <string>

namespace mm::test {

struct CommandResult {
  int status;          // as pclose gives it: 0 for success
  std::string output;  // stdout and stderr together
};

inline CommandResult run_command(const std::string& command_line) {
  const std::string cmd = command_line + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string output;
  std::array<char, 4096> buf{};
  while (pipe && fgets(buf.data(), buf.size(), pipe)) output += buf.data();
  const int status = pipe ? pclose(pipe) : -1;
  return {status, output};
}

}  // namespace mm::test
