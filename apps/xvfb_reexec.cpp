#include "apps/xvfb_reexec.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace fs = std::filesystem;

namespace trench::apps {

bool program_on_path(const std::string& prog) {
  const char* path = std::getenv("PATH");
  if (!path) return false;
  std::stringstream ss(path);
  std::string d;
  while (std::getline(ss, d, ':'))
    if (!d.empty() && ::access((fs::path(d) / prog).c_str(), X_OK) == 0) return true;
  return false;
}

void reexec_under_xvfb(const char* label, const std::string& why_no_display, std::string& why_not) {
  if (std::getenv("TRENCH_UNDER_XVFB") != nullptr) {
    why_not = "already under xvfb-run";
    return;
  }
  if (!program_on_path("xvfb-run")) {
    why_not = "xvfb-run is not installed";
    return;
  }
  std::vector<std::string> cmd;
  {
    std::ifstream f("/proc/self/cmdline", std::ios::binary);
    std::string a;
    while (std::getline(f, a, '\0')) cmd.push_back(a);
  }
  if (cmd.empty()) {
    why_not = "the command line could not be read";
    return;
  }
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) cmd[0] = self.string();
  std::fprintf(stderr, "%s: no X display (%s): re-running under xvfb-run -a for the offscreen pictures\n", label,
               why_no_display.c_str());
  std::fflush(stderr);
  ::setenv("TRENCH_UNDER_XVFB", "1", 1);
  std::vector<std::string> args{"xvfb-run", "-a", "-s", "-screen 0 1920x1080x24"};
  args.insert(args.end(), cmd.begin(), cmd.end());
  std::vector<char*> argv;
  for (auto& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  ::execvp("xvfb-run", argv.data());
  why_not = std::string("cannot execute xvfb-run: ") + std::strerror(errno);
}

void reexec_under_xvfb_or_skip_pictures(const char* label, bool has_display, const std::string& why_no_display) {
  if (has_display) return;
  std::string why_not;
  reexec_under_xvfb(label, why_no_display, why_not);   // returns only when it could not re-run
  std::fprintf(stderr, "%s: no X display (%s; %s): the PNGs will be skipped\n", label, why_no_display.c_str(), why_not.c_str());
}

std::string pictures_not_drawn_no_display(const std::string& why_no_display, const std::string& files) {
  return "no X display (" + why_no_display + "): " + files +
         " not drawn. Run under `xvfb-run -a` (package xvfb; the command re-runs itself under it when xvfb-run is "
         "installed) or with DISPLAY set.";
}

}  // namespace trench::apps
