#include "runs/progress.hpp"

#include <unistd.h>

#include <algorithm>

namespace trench {

Progress::Progress(std::string label, double t_end, double log_every_s)
    : label_(std::move(label)), t_end_(t_end), log_every_(log_every_s), tty_(::isatty(2)) {
  start_ = last_ = std::chrono::steady_clock::now();
}

void Progress::update(double t_sim, long long steps) {
  if (steps0_ < 0) steps0_ = steps;
  auto now = std::chrono::steady_clock::now();
  double since = std::chrono::duration<double>(now - last_).count();
  if (since < (tty_ ? 0.5 : log_every_)) return;
  last_ = now;
  print(t_sim, steps, false);
}

void Progress::finish(double t_sim, long long steps) {
  if (steps0_ < 0) steps0_ = steps;
  print(t_sim, steps, true);
}

void Progress::print(double t_sim, long long steps, bool final) {
  double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  double frac = t_end_ > 0 ? std::clamp(t_sim / t_end_, 0.0, 1.0) : 1.0;
  double sps = el > 0 ? (steps - steps0_) / el : 0;
  double eta = frac > 0 ? el * (1 - frac) / frac : 0;
  std::fprintf(stderr, "%s%s %5.1f%%  t = %.4g s of %.4g s  %.0f steps/s  elapsed %.0f s  ETA %.0f s%s",
               tty_ ? "\r" : "", label_.c_str(), 100 * frac, t_sim, t_end_, sps, el, final ? 0.0 : eta,
               tty_ ? (final ? "\n" : "   ") : "\n");
  std::fflush(stderr);
}

}  // namespace trench
