#include <catch2/catch.hpp>

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkUnsignedCharArray.h>

#include <filesystem>

#include "viz_offscreen/viz.hpp"

namespace fs = std::filesystem;

TEST_CASE("viz_png_stats counts colours and non-background pixels", "[viz]") {
  // 40 × 20 white image; a 10 × 5 red block at the top-left, one blue pixel at bottom-right.
  const int w = 40, h = 20;
  vtkNew<vtkImageData> im;
  im->SetDimensions(w, h, 1);
  im->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto* px = static_cast<unsigned char*>(im->GetScalarPointer());
  for (int i = 0; i < w * h * 3; ++i) px[i] = 255;
  auto set = [&](int x, int y_from_top, viz::Rgb c) {
    unsigned char* p = px + 3 * ((h - 1 - y_from_top) * w + x);  // VTK rows run bottom-up
    p[0] = c.r, p[1] = c.g, p[2] = c.b;
  };
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 10; ++x) set(x, y, {200, 0, 0});
  set(w - 1, h - 1, {0, 0, 200});
  const auto dir = fs::current_path() / "viz_test_output" / "png_stats";
  fs::create_directories(dir);
  const auto path = dir / "synthetic.png";
  vtkNew<vtkPNGWriter> writer;
  writer->SetFileName(path.c_str());
  writer->SetInputData(im);
  writer->Write();

  // Bottom-left pixel is white: the background.
  const auto st = viz::png_stats(path);
  CHECK(st.width == w);
  CHECK(st.height == h);
  CHECK(st.components == 3);
  CHECK(st.background == viz::Rgb{255, 255, 255});
  CHECK(st.distinct_colours == 3);
  CHECK(st.non_background_fraction == Approx(51.0 / (w * h)));
  // Against red as "background", everything else differs.
  CHECK(viz::png_stats(path, viz::Rgb{200, 0, 0}).non_background_fraction ==
        Approx(1.0 - 50.0 / (w * h)));

  CHECK(viz::png_count_near(path, {200, 0, 0}, 0) == 50);
  CHECK(viz::png_count_near(path, {190, 10, 5}, 10) == 50);
  CHECK(viz::png_count_near(path, {190, 10, 5}, 9) == 0);
  // Region with the origin at the top-left: the red block is there, not at the bottom.
  CHECK(viz::png_count_near(path, {200, 0, 0}, 0, viz::PixelRect{0, 0, 10, 5}) == 50);
  CHECK(viz::png_count_near(path, {200, 0, 0}, 0, viz::PixelRect{0, 15, 10, 5}) == 0);
  CHECK(viz::png_count_near(path, {0, 0, 200}, 0, viz::PixelRect{30, 10, 100, 100}) == 1);

  CHECK_THROWS_AS(viz::png_stats(dir / "missing.png"), std::runtime_error);
}
