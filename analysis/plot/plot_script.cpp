#include "analysis/plot/plot_script.hpp"

#include <cstdlib>
#include <fmt/format.h>
#include <stdexcept>
#include <sys/wait.h>
#include <unistd.h>

namespace mm::analysis {

namespace {
// Single-quote for /bin/sh: the only character needing care inside '...' is ' itself.
std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}
}  // namespace

void run_plot_script(const std::vector<std::string>& args) {
  const char* override_script = std::getenv("MM_PLOT_SCRIPT");
  // Debian's interpreter, which has python3-matplotlib, even when another python3 is first on PATH.
  const char* python = access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
  std::string command = std::string(python) + " " +
                        shell_quote(override_script ? override_script : MM_PLOT_SCRIPT);
  for (const auto& a : args) command += " " + shell_quote(a);
  const int status = std::system(command.c_str());
  if (status != 0)
    throw std::runtime_error(fmt::format("plotting failed (exit code {}; the script's reason is the line above): `{}`",
                                         WIFEXITED(status) ? WEXITSTATUS(status) : status, command));
}

}  // namespace mm::analysis
