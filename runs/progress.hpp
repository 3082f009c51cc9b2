#pragma once
// Progress of a long run: a live line on a terminal (percent, simulated time, steps per second,
// ETA), plain log lines every `log_every` seconds otherwise.
#include <chrono>
#include <cstdio>
#include <string>

namespace trench {

class Progress {
 public:
  Progress(std::string label, double t_end, double log_every_s = 10.0);
  void update(double t_sim, long long steps);   // cheap; prints at most a few times per second
  void finish(double t_sim, long long steps);

 private:
  void print(double t_sim, long long steps, bool final);
  std::string label_;
  double t_end_, log_every_;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_;
  long long steps0_ = -1;
};

}  // namespace trench
