#include "viz_offscreen/render_util.hpp"

#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkRenderWindow.h>
#include <vtkTextProperty.h>
#include <vtkWindowToImageFilter.h>

#include <stdexcept>
#include <string>

#include "viz_offscreen/atomic_file.hpp"

namespace viz::detail {

void write_window_png(vtkRenderWindow* window, const std::filesystem::path& path) {
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  write_atomically(path, [&](const std::filesystem::path& tmp) {
    vtkNew<vtkPNGWriter> writer;
    writer->SetFileName(tmp.c_str());
    writer->SetInputConnection(grab->GetOutputPort());
    writer->Write();
    if (writer->GetErrorCode() != 0)
      throw std::runtime_error("viz_offscreen: PNG write failed for " + path.string());
  });
}

Rgb text_colour_for(Rgb bg) {
  const double lum = 0.2126 * bg.r + 0.7152 * bg.g + 0.0722 * bg.b;
  return lum > 128 ? Rgb{20, 20, 20} : Rgb{240, 240, 240};
}

void apply_font(vtkTextProperty* tp, bool bold) {
  static const std::string regular = [] {
    for (const char* p : {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                          "/usr/share/fonts/dejavu/DejaVuSans.ttf"})
      if (std::filesystem::is_regular_file(p)) return std::string(p);
    return std::string();
  }();
  static const std::string heavy = [] {
    for (const char* p : {"/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf",
                          "/usr/share/fonts/dejavu/DejaVuSans-Bold.ttf"})
      if (std::filesystem::is_regular_file(p)) return std::string(p);
    return std::string();
  }();
  const std::string& file = bold && !heavy.empty() ? heavy : regular;
  if (bold) tp->BoldOn();
  if (file.empty()) return;
  tp->SetFontFamily(VTK_FONT_FILE);
  tp->SetFontFile(file.c_str());
}

void set_colour(vtkTextProperty* tp, Rgb c) { tp->SetColor(c.r / 255.0, c.g / 255.0, c.b / 255.0); }

}  // namespace viz::detail
