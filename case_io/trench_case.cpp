#include "case_io/trench_case.hpp"
#include "case_io/toml_guard.hpp"

#include <filesystem>
#include <sstream>

#include "case_io/soil_bin_case.hpp"

namespace fs = std::filesystem;

namespace trench::cases {

namespace {

std::string resolve(const std::string& dir, const std::string& p) {
  if (p.empty()) return p;
  fs::path q(p);
  if (q.is_absolute() || dir.empty()) return q.string();
  return (fs::path(dir) / q).lexically_normal().string();
}

void read_root(const toml::table& root, const std::string& file, TrenchCase& c) {
  TableReader top(root, file, "top level");
  const toml::table* sb = top.subtable("soil_bin");
  if (!sb) throw CaseError(file + ": missing [soil_bin] table (the soil bin to trench)");
  {
    TableReader r(*sb, file, "soil_bin");
    read_soil_bin(r, c.spec);
    r.finish();
  }
  auto& p = c.run;
  if (const toml::table* t = top.subtable("tool")) {
    TableReader r(*t, file, "tool");
    c.mesh = resolve(c.dir, r.string("mesh", ""));
    c.mesh_scale = r.positive("unit_scale", c.mesh_scale);
    p.depth = r.positive("depth", p.depth);
    if (!(p.depth < c.spec.depth)) r.fail("depth", "a depth less than the bin depth " + std::to_string(c.spec.depth) + " m");
    p.tool_density = r.positive("density", p.tool_density);
    r.finish();
  }
  if (const toml::table* t = top.subtable("trench")) {
    TableReader r(*t, file, "trench");
    if (r.has("speed_kmh") && r.has("field_speed")) r.fail("field_speed", "either speed_kmh or field_speed, not both");
    if (r.has("speed_kmh")) p.field_speed = r.positive("speed_kmh") / 3.6;
    p.field_speed = r.positive("field_speed", p.field_speed);
    p.start_x = r.number("start_x", p.start_x);
    p.accel_distance = r.positive("accel_distance", p.accel_distance);
    p.hold_distance = r.positive("hold_distance", p.hold_distance);
    p.decel_distance = r.positive("decel_distance", p.decel_distance);
    p.end_clearance = r.non_negative("end_clearance", p.end_clearance);
    p.settle_after = r.non_negative("settle_after", p.settle_after);
    p.sample_interval = r.positive("sample_interval", p.sample_interval);
    p.escape_height = r.positive("escape_height", p.escape_height);
    const long long ss = r.integer("substeps", p.substeps);
    if (ss < 1 || ss > 1000) r.fail("substeps", "an integer in [1, 1000]");
    p.substeps = static_cast<int>(ss);
    p.joint_erp = r.positive("joint_erp", p.joint_erp);
    if (p.joint_erp > 1) r.fail("joint_erp", "a value in (0, 1]");
    c.soil_bin_file = resolve(c.dir, r.string("soil_bin_file", ""));
    const double x_end = p.start_x + p.accel_distance + p.hold_distance + p.decel_distance;
    if (x_end > c.spec.length - p.end_clearance)
      r.fail("decel_distance", "a track that stops the tool tip before the far wall: start_x + accel + hold + decel = " +
                                   std::to_string(x_end) + " m > bin length " + std::to_string(c.spec.length) +
                                   " m - end_clearance");
    r.finish();
  }
  if (const toml::table* t = top.subtable("measure")) {
    TableReader r(*t, file, "measure");
    const long long n = r.integer("stations", p.stations);
    if (n < 1 || n > 1000) r.fail("stations", "an integer in [1, 1000]");
    p.stations = static_cast<int>(n);
    const long long sd = r.integer("seed", static_cast<long long>(p.station_seed));
    if (sd < 0) r.fail("seed", "an integer >= 0");
    p.station_seed = static_cast<std::uint64_t>(sd);
    p.station_half_window = r.non_negative("half_window", p.station_half_window);
    p.profile_bin_width = r.non_negative("bin_width", p.profile_bin_width);
    p.ridge_search = r.non_negative("ridge_search", p.ridge_search);
    p.wall_margin = r.non_negative("wall_margin", p.wall_margin);
    r.finish();
  }
  if (const toml::table* t = top.subtable("output")) {
    TableReader r(*t, file, "output");
    auto& o = c.output;
    o.pictures = r.boolean("pictures", o.pictures);
    o.snapshot_times = r.numbers("snapshot_times", o.snapshot_times);
    for (double s : o.snapshot_times)
      if (!(s >= 0)) r.fail("snapshot_times", "times >= 0 s");
    o.paraview_interval = r.non_negative("paraview_interval", o.paraview_interval);
    const long long w = r.integer("image_width", o.image_width), h = r.integer("image_height", o.image_height);
    if (w < 64 || w > 8192) r.fail("image_width", "an integer in [64, 8192]");
    if (h < 64 || h > 8192) r.fail("image_height", "an integer in [64, 8192]");
    o.image_width = static_cast<int>(w);
    o.image_height = static_cast<int>(h);
    o.log_every = r.positive("log_every", o.log_every);
    r.finish();
  }
  if (const toml::array* ea = top.array_of_tables("effects")) {
    int k = 0;
    for (const auto& node : *ea) {
      TableReader r(*node.as_table(), file, "effects." + std::to_string(k++));
      const std::string name = r.string("name");
      const diagnosis::EffectDef* d = diagnosis::find_effect(name);
      if (!d) r.fail("name", "one of the registered effects: " + diagnosis::effect_names());
      diagnosis::EffectValues given;
      for (const auto& p : d->params) {
        if (!r.has(p.name)) continue;
        const double v = r.number(p.name);
        const std::string bad = diagnosis::check_param_value(p, v);
        if (!bad.empty()) r.fail(p.name, bad);
        given[p.name] = v;
      }
      r.finish();   // any other key: "unknown key"
      if (d->check) {
        diagnosis::EffectValues all = given;
        for (const auto& p : d->params) all.emplace(p.name, p.def);
        const auto [key, expected] = d->check(all);
        if (!key.empty()) r.fail(key, expected + (r.has(key) ? "" : " (the default applies)"));
      }
      c.effects.push_back(diagnosis::make_effect(name, given));
    }
  }
  top.finish();
}

}  // namespace

void load_trench_case(const std::string& path, TrenchCase& out) {
  out.path = path;
  out.dir = fs::path(path).parent_path().string();
  toml::table root = parse_file(path);
  expand_includes(root, path);
  read_root(root, path, out);
}

void load_trench_case_text(const std::string& text, const std::string& label, const std::string& dir,
                           TrenchCase& out) {
  out.path = label;
  out.dir = dir;
  toml::table root;
  if (const std::string bad = trench_toml::guard(text); !bad.empty()) throw CaseError(label + ":" + bad);
  try {
    root = toml::parse(text, label);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << label << ":" << e.source().begin.line << ":" << e.source().begin.column << ": TOML syntax error: "
       << e.description();
    throw CaseError(os.str());
  }
  expand_includes(root, (fs::path(dir) / fs::path(label).filename()).string());
  read_root(root, label, out);
}

}  // namespace trench::cases
