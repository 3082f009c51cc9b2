// write_recording (diagnosis/recording.hpp): a recording in memory to its folder, written into a
// temporary sibling and renamed into place; numbers in the shortest form that reads back exactly.
#include "diagnosis/recording.hpp"

#include <unistd.h>

#include <charconv>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <system_error>

#include "diagnosis/recording_detail.hpp"

namespace diagnosis {

using recording_detail::fail;
using recording_detail::num;

namespace {

namespace fs = std::filesystem;

std::string toml_num(double v) {
  std::string s = num(v);
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";   // a TOML float, not an integer
  return s;
}

std::string toml_str(const std::string& s) {
  std::string o = "\"";
  for (unsigned char ch : s) {
    switch (ch) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\r': o += "\\r"; break;
      case '\t': o += "\\t"; break;
      default:
        if (ch < 0x20 || ch == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", ch);
          o += buf;
        } else {
          o += static_cast<char>(ch);
        }
    }
  }
  return o + "\"";
}

std::string csv_text(const std::string& s) {
  std::string o = "\"";
  for (char ch : s) o += (ch == '"') ? std::string("\"\"") : std::string(1, ch);
  return o + "\"";
}

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  if (!out) fail(p.string() + ": cannot open for writing");
  out << text;
  out.close();
  if (!out) fail(p.string() + ": write error");
}

}  // namespace

void write_recording(const Recording& rec, const fs::path& dir_in) {
  validate_recording(rec);
  fs::path dir = dir_in.lexically_normal();
  if (dir.filename().empty()) dir = dir.parent_path();
  if (dir.empty()) fail(dir_in.string() + ": not a folder name");
  const Conditions& c = rec.conditions;

  std::ostringstream toml;
  toml << "# trench-simulation recording (diagnosis/recording.hpp describes the folder)\n"
       << "[recording]\nname = " << toml_str(c.name) << "\n";
  if (!c.source.empty()) toml << "source = " << toml_str(c.source) << "\n";
  toml << "\n[conditions]\ndepth_m = " << toml_num(c.depth)
       << "\nnominal_speed_mps = " << toml_num(c.nominal_speed)
       << "\nbin_length_m = " << toml_num(c.bin_length) << "\ndata_zone_m = [" << toml_num(c.zone_x0)
       << ", " << toml_num(c.zone_x1) << "]\nstations_m = [";
  for (std::size_t i = 0; i < c.stations.size(); ++i)
    toml << (i ? ", " : "") << toml_num(c.stations[i]);
  toml << "]\n";
  if (c.noise_force || c.noise_profile) {
    toml << "\n[noise]\n";
    if (c.noise_force) toml << "force_N = " << toml_num(*c.noise_force) << "\n";
    if (c.noise_profile) toml << "profile_m = " << toml_num(*c.noise_profile) << "\n";
  }

  std::string force = rec.force.speed ? "x_m,t_s,fx_N,fz_N,speed_mps\n" : "x_m,t_s,fx_N,fz_N\n";
  for (std::size_t i = 0; i < rec.force.size(); ++i) {
    for (double v : {rec.force.x[i], rec.force.t[i], rec.force.fx[i], rec.force.fz[i]}) {
      force += num(v);
      force += ',';
    }
    if (rec.force.speed)
      force += num((*rec.force.speed)[i]);
    else
      force.pop_back();   // the last comma
    force += '\n';
  }
  std::string prof = "station_x_m,y_m,z_m\n";
  for (const StationProfile& p : rec.profiles)
    for (std::size_t j = 0; j < p.y.size(); ++j)
      prof += num(p.station_x) + "," + num(p.y[j]) + "," + num(p.z[j]) + "\n";
  std::string lab = "layer,test,normal_stress_kPa,value\n";
  for (const LabRow& l : rec.lab)
    lab += csv_text(l.layer) + "," + csv_text(l.test) + "," +
           (l.normal_stress ? num(*l.normal_stress) : std::string()) + "," + num(l.value) + "\n";

  // Temporary sibling, then rename into place.
  const std::string tag = std::to_string(::getpid()) + "-" +
      std::to_string(std::chrono::steady_clock::now().time_since_epoch().count());
  const fs::path parent = dir.has_parent_path() ? dir.parent_path() : fs::path(".");
  std::string base(1, '.');   // hidden siblings .NAME.tmp-TAG, .NAME.old-TAG
  base.append(dir.filename().string());
  const fs::path tmp = parent / (base + ".tmp-" + tag);
  const fs::path old = parent / (base + ".old-" + tag);
  std::error_code ec;
  if (!fs::is_directory(parent)) fail(parent.string() + ": parent folder does not exist");
  if (fs::exists(dir) && !fs::is_directory(dir)) fail(dir.string() + ": exists and is not a folder");
  try {
    fs::create_directory(tmp);
    write_file(tmp / "recording.toml", toml.str());
    write_file(tmp / "force.csv", force);
    write_file(tmp / "profiles.csv", prof);
    if (!rec.lab.empty()) write_file(tmp / "lab.csv", lab);
    const bool existed = fs::exists(dir);
    if (existed) fs::rename(dir, old);
    fs::rename(tmp, dir);
    if (existed) fs::remove_all(old, ec);
  } catch (const fs::filesystem_error& e) {
    fs::remove_all(tmp, ec);
    fail(dir.string() + ": cannot write the recording: " + e.what());
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
}

}  // namespace diagnosis
