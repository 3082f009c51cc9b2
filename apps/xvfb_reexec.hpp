#pragma once
// The commands that draw offscreen pictures need an X server. Without one, they re-run
// themselves, once, under `xvfb-run -a` (Xvfb + Mesa's software renderer); the variable
// TRENCH_UNDER_XVFB marks the child so that it never loops.
#include <string>

namespace trench::apps {

bool program_on_path(const std::string& prog);

// Replaces this process by the same command line under xvfb-run. Returns only when that is not
// possible (already the child, xvfb-run not installed, no command line, exec failed), with the
// reason in why_not. `label` prefixes the message printed before the re-run.
void reexec_under_xvfb(const char* label, const std::string& why_no_display, std::string& why_not);

// For commands whose pictures are optional: without a display (has_display false, the reason in
// why_no_display) re-runs under xvfb-run when it can (does not return), else prints
// "<label>: no X display (...): the PNGs will be skipped" and returns.
void reexec_under_xvfb_or_skip_pictures(const char* label, bool has_display, const std::string& why_no_display);

// What a picture module says when it draws nothing for want of a display: "no X display (why):
// <files> not drawn. Run under `xvfb-run -a` ... or with DISPLAY set."
std::string pictures_not_drawn_no_display(const std::string& why_no_display, const std::string& files);

}  // namespace trench::apps
