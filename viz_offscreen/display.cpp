#include "viz_offscreen/display.hpp"

#include <X11/Xlib.h>

#include <chrono>
#include <cstdlib>
#include <map>
#include <mutex>
#include <thread>

namespace viz {
namespace {

// An X server resets when its last client disconnects, and a connection attempt made during the
// reset fails. VTK opens and closes its own connection for every render window, so a process
// rendering several pictures in a row (under `xvfb-run`, where it is often the only client) would
// race those resets: VTK then prints "bad X server connection" and aborts. We therefore keep one
// connection per DISPLAY value open for the life of the process, which holds the server up, and
// retry the first connection briefly in case it lands in a reset started by another process.
std::mutex g_mutex;
std::map<std::string, Display*> g_connections;  // deliberately never closed

Display* open_with_retry() {
  for (int attempt = 0;; ++attempt) {
    if (Display* d = XOpenDisplay(nullptr)) return d;
    if (attempt == 4) return nullptr;
    std::this_thread::sleep_for(std::chrono::milliseconds(50 * (attempt + 1)));
  }
}

}  // namespace

bool display_available(std::string* why) {
  const char* env = std::getenv("DISPLAY");
  if (env == nullptr || *env == '\0') {
    if (why) *why = "the DISPLAY environment variable is not set";
    return false;
  }
  std::lock_guard<std::mutex> lock(g_mutex);
  if (g_connections.count(env)) return true;
  Display* d = open_with_retry();
  if (d == nullptr) {
    if (why) *why = std::string("cannot open X display DISPLAY='") + env + "'";
    return false;
  }
  g_connections.emplace(env, d);
  return true;
}

void require_display() {
  std::string why;
  if (!display_available(&why)) {
    throw DisplayError(
        "viz_offscreen: no X server for offscreen rendering (" + why +
        "). Debian's VTK 9.1 renders offscreen through GLX and needs an X server; on a headless "
        "machine run the program under `xvfb-run -a` (package xvfb).");
  }
}

}  // namespace viz
