#pragma once
// Progress of a long run: a live line on a terminal (percent, simulated time, steps per second,
// ETA), plain log lines every `log_every` seconds otherwise.
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "dem/soil_bin.hpp"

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

// The progress lines of a soil-bin build (dem::build_soil_bin's callback): one Progress per stage,
// labelled "<prefix><stage> (<n> particles<suffix>)", its fraction that of the stage's step cap (a
// stage ends earlier once the bed is quiet).
class SoilBinProgressLines {
 public:
  SoilBinProgressLines(std::string prefix, std::string suffix, double dt, double log_every_s = 10.0)
      : prefix_(std::move(prefix)), suffix_(std::move(suffix)), dt_(dt), log_every_(log_every_s) {}
  void operator()(const dem::SoilBinProgress& p) {
    if (p.stage != stage_) {
      if (prog_) prog_->finish(p.time, p.stage_steps);
      stage_ = p.stage;
      prog_ = std::make_unique<Progress>(prefix_ + p.stage + " (" + std::to_string(p.particles) + " particles" + suffix_ + ")",
                                         static_cast<double>(p.max_steps) * dt_, log_every_);
    }
    prog_->update(static_cast<double>(p.stage_steps) * dt_, p.stage_steps);
  }
  void finish(double t_sim, long long steps) {
    if (prog_) prog_->finish(t_sim, steps);
  }

 private:
  std::string prefix_, suffix_, stage_;
  double dt_, log_every_;
  std::unique_ptr<Progress> prog_;
};

}  // namespace trench
