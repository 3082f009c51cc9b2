#pragma once
// Debian 12's VTK 9.1 renders offscreen through GLX, so it needs an X server (Xvfb on a headless
// machine: `xvfb-run -a`). Without one, VTK prints "bad X server connection" and calls abort().
// Every rendering entry point calls require_display() first, which throws DisplayError instead.
#include <stdexcept>
#include <string>

namespace viz {

class DisplayError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// True when an X display can be opened (DISPLAY set and reachable). On false, *why (if given)
/// receives a human-readable reason. On success one connection to that display is kept open for
/// the rest of the process, so the X server does not reset between VTK's own connections (a
/// connection attempted during a reset fails and VTK 9.1 then aborts).
bool display_available(std::string* why = nullptr);

/// Throws DisplayError with a clear message (and the `xvfb-run -a` hint) if no X display.
void require_display();

}  // namespace viz
