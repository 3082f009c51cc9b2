// gen-shovel: writes a parametric trenching shovel as a binary STL in metres, and prints its
// dimensions and mass properties. Two styles: `ridger` (tool/ridger.hpp, the default shovel,
// meshes/shovel_default.stl) and `share` (tool/shovel.hpp, the flat winged share,
// meshes/share_v.stl). See meshes/README.md.
#include "tool/mesh.hpp"
#include "tool/ridger.hpp"
#include "tool/shovel.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>

int main(int argc, char** argv) {
  tool::ShovelParams p;
  tool::RidgerParams rp;
  std::string output = "shovel.stl", style = "ridger";
  double density = 7850.0;
  CLI::App app{"Write a trenching shovel as a closed binary STL in metres: style ridger (a "
               "pointed share whose wings are tall faces rising through the surface; the "
               "default) or share (a flat V-shaped winged share on a shank). Frame: x forward, "
               "y left, z up, origin on the soil surface above the share tip."};
  app.add_option("-o,--output", output, "output STL path")->capture_default_str();
  app.add_option("--style", style, "ridger or share")
      ->check(CLI::IsMember({"ridger", "share"}))
      ->capture_default_str();
  double width = p.width, depth = p.depth, sweep = p.sweep_deg;
  int subdivisions = p.subdivisions;
  app.add_option("--width", width, "span across the wing tips [m]")->capture_default_str();
  app.add_option("--depth", depth, "working depth of the share tip below the surface [m]")
      ->capture_default_str();
  app.add_option("--sweep", sweep, "cutting edge angle to the travel direction [deg]")
      ->capture_default_str();
  app.add_option("--subdivisions", subdivisions, "split each facet triangle into n^2")
      ->capture_default_str();
  app.add_option("--top", rp.top, "ridger: z of the top face above the surface [m]")
      ->capture_default_str();
  app.add_option("--tail", rp.tail, "ridger: straight side walls behind the wings [m]")
      ->capture_default_str();
  double rake = p.rake_deg;
  app.add_option("--rake", rake, "rake angle along the centre line [deg]")->capture_default_str();
  app.add_option("--wing-tilt", p.wing_tilt_deg, "share: outward fall of each wing surface [deg]")
      ->capture_default_str();
  app.add_option("--share-length", p.share_length, "share: tip to share back on the centre line [m]")
      ->capture_default_str();
  app.add_option("--wing-chord", p.wing_chord, "share: wing tip edge length along x [m]")
      ->capture_default_str();
  app.add_option("--thickness", p.thickness, "share: plate thickness at the back of the share [m]")
      ->capture_default_str();
  app.add_option("--edge-thickness", p.edge_thickness, "share: thickness at the cutting edge [m]")
      ->capture_default_str();
  app.add_option("--shank-thickness", p.shank_thickness, "share: shank plate thickness [m]")
      ->capture_default_str();
  app.add_option("--shank-offset", p.shank_offset, "share: tip to the shank nose [m]")
      ->capture_default_str();
  app.add_option("--shank-length", p.shank_length, "share: shank length along x [m]")
      ->capture_default_str();
  app.add_option("--shank-nose", p.shank_nose, "share: length of the shank's wedge nose [m]")
      ->capture_default_str();
  app.add_option("--shank-top", p.shank_top, "share: z of the shank top [m]")->capture_default_str();
  app.add_option("--density", density, "density for the printed mass [kg/m^3]")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  try {
    p.width = rp.width = width;
    p.depth = rp.depth = depth;
    p.sweep_deg = rp.sweep_deg = sweep;
    p.subdivisions = rp.subdivisions = subdivisions;
    p.rake_deg = rp.rake_deg = rake;
    const bool ridger = style == "ridger";
    tool::TriangleMesh mesh = ridger ? tool::make_ridger(rp) : tool::make_shovel(p);
    char header[81];
    if (ridger)
      std::snprintf(header, sizeof header, "gen-shovel ridger m: W%.3f D%.3f rake%.1f sweep%.1f top%.3f",
                    rp.width, rp.depth, rp.rake_deg, rp.sweep_deg, rp.top);
    else
      std::snprintf(header, sizeof header, "gen-shovel m: W%.3f D%.3f rake%.1f sweep%.1f tilt%.1f",
                    p.width, p.depth, p.rake_deg, p.sweep_deg, p.wing_tilt_deg);
    tool::write_stl_binary(output, mesh, header);
    tool::TriangleMesh check = mesh;
    const tool::MeshReport r = tool::validate_mesh(check, output, density);
    std::cout << "wrote " << output << "\n"
              << (ridger ? tool::describe(rp) : tool::describe(p)) << "triangles = " << r.triangles << "\n"
              << "vertices = " << r.vertices << "\n"
              << "boundary_edges = " << r.topology.boundary_edges << "\n"
              << "bounds_min = " << r.bounds.min().transpose() << " m\n"
              << "bounds_max = " << r.bounds.max().transpose() << " m\n"
              << "area = " << r.area << " m^2\n";
    if (r.solid) {
      std::cout << "volume = " << r.solid->volume << " m^3\n"
                << "mass = " << r.solid->mass << " kg (density " << density << ")\n"
                << "centroid = " << r.solid->centroid.transpose() << " m\n"
                << "inertia_about_centroid [kg m^2] =\n"
                << r.solid->inertia << "\n";
    }
    for (const auto& w : r.warnings) std::cout << "warning: " << w << "\n";
    return r.solid && r.topology.boundary_edges == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "gen-shovel: " << e.what() << "\n";
    return 2;
  }
}
