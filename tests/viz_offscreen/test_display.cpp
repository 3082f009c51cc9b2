#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

#include "tests/viz_offscreen/synthetic_bed.hpp"
#include "viz_offscreen/viz.hpp"

namespace fs = std::filesystem;

namespace {

// Sets (or unsets) DISPLAY for the scope.
class DisplayOverride {
 public:
  explicit DisplayOverride(const char* value) {
    if (const char* old = std::getenv("DISPLAY")) old_ = old;
    if (value) setenv("DISPLAY", value, 1);
    else unsetenv("DISPLAY");
  }
  ~DisplayOverride() {
    if (old_) setenv("DISPLAY", old_->c_str(), 1);
    else unsetenv("DISPLAY");
  }

 private:
  std::optional<std::string> old_;
};

viz::SnapshotSpec small_spec(const viz_test::Bed& bed, const fs::path& path) {
  viz::SnapshotSpec s;
  s.particles = {bed.position, bed.radius, {}, "", {}, bed.layer};
  s.width = 200;
  s.height = 100;
  s.path = path;
  return s;
}

}  // namespace

TEST_CASE("viz_display missing X server gives a clear error, not a crash", "[viz]") {
  const auto dir = fs::current_path() / "viz_test_output" / "nodisplay";
  fs::create_directories(dir);
  const auto bed = viz_test::make_bed(5, 5, 3, 0.01);
  for (const char* value : {static_cast<const char*>(nullptr), "", ":987"}) {
    DYNAMIC_SECTION("DISPLAY=" << (value ? value : "(unset)")) {
      DisplayOverride d(value);
      std::string why;
      CHECK_FALSE(viz::display_available(&why));
      CHECK_FALSE(why.empty());
      try {
        viz::render_snapshot(small_spec(bed, dir / "snap.png"));
        FAIL("render_snapshot did not throw");
      } catch (const viz::DisplayError& e) {
        const std::string msg = e.what();
        CHECK(msg.find("X server") != std::string::npos);
        CHECK(msg.find("xvfb-run -a") != std::string::npos);
      }
      viz::PlotSpec plot;
      plot.series = {{"a", {0, 1}, {0, 1}}};
      plot.path = dir / "plot.png";
      CHECK_THROWS_AS(viz::render_plot(plot), viz::DisplayError);
      CHECK_FALSE(fs::exists(dir / "snap.png"));
      CHECK_FALSE(fs::exists(dir / "plot.png"));
    }
  }
}

TEST_CASE("viz_display a child process without DISPLAY exits cleanly", "[viz]") {
  // Without the check VTK 9.1 would abort() the process; the child must instead catch the error.
  const auto dir = fs::current_path() / "viz_test_output" / "nodisplay_child";
  fs::create_directories(dir);
  const auto bed = viz_test::make_bed(5, 5, 3, 0.01);
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    unsetenv("DISPLAY");
    int code = 1;
    try {
      viz::render_snapshot(small_spec(bed, dir / "snap.png"));
      code = 2;
    } catch (const viz::DisplayError&) {
      code = 42;
    } catch (...) {
      code = 3;
    }
    _exit(code);
  }
  int status = 0;
  REQUIRE(waitpid(pid, &status, 0) == pid);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 42);
}
