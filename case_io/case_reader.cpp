#include "case_io/case_reader.hpp"

#include <optional>

#include "common/text.hpp"
#include "case_io/toml_guard.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <type_traits>

namespace trench::cases {

namespace {
// A node merged in from an included file carries that file's name in its source region.
std::string pos(const std::string& file, const toml::source_region& r) {
  std::ostringstream os;
  os << (r.path && !r.path->empty() ? *r.path : file) << ":" << r.begin.line << ":" << r.begin.column;
  return os.str();
}

using trench_toml::got_text;   // case_io/toml_guard.hpp
}  // namespace

std::string read_text(const std::string& path) {
  if (auto t = trench::text::read_file(path)) return *t;
  throw CaseError(path + ": cannot open");
}

toml::table parse_file(const std::string& path) {
  try {
    const std::optional<std::string> text = trench::text::read_file(path);
    if (!text) throw std::runtime_error("cannot open or read it");
    const std::string& t = *text;
    // toml++ 3.3.0 must not see what it cannot read safely (case_io/toml_guard.hpp)
    if (const std::string bad = trench_toml::guard(t); !bad.empty()) throw CaseError(path + ":" + bad);
    return toml::parse(t, path);
  } catch (const CaseError&) {
    throw;
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << path << ":" << e.source().begin.line << ":" << e.source().begin.column << ": TOML syntax error: "
       << e.description();
    throw CaseError(os.str());
  } catch (const std::exception& e) {
    throw CaseError(path + ": cannot read case file: " + e.what());
  }
}

namespace {
// Moves (not copies) the nodes of src into dst: a toml++ copy drops the source region, a move
// keeps it, so that errors still name the line of the file a key came from.
void merge_tables(toml::table& dst, toml::table&& src) {
  for (auto&& [k, v] : src) {
    toml::table* st = v.as_table();
    toml::table* dt = dst[k].as_table();
    if (st && dt) {
      merge_tables(*dt, std::move(*st));
    } else {
      dst.erase(k);
      const toml::key& key = k;   // clang 14 cannot capture a structured binding
      v.visit([&](auto&& n) { dst.insert(key, std::move(n)); });
    }
  }
}

void expand(toml::table& root, const std::string& file, std::vector<std::string>& chain) {
  const toml::node* inc = root.get("include");
  if (!inc) return;
  std::vector<std::string> names;
  if (auto s = inc->value<std::string>()) {
    names.push_back(*s);
  } else if (const toml::array* a = inc->as_array()) {
    for (const auto& e : *a) {
      auto s = e.value<std::string>();
      if (!s) throw CaseError(pos(file, e.source()) + ": key 'include': expected file names (strings)");
      names.push_back(*s);
    }
  } else {
    throw CaseError(pos(file, inc->source()) + ": key 'include': expected a file name or a list of them");
  }
  const toml::source_region where = inc->source();
  root.erase("include");
  toml::table merged;
  for (const auto& n : names) {
    const std::string path = (std::filesystem::path(file).parent_path() / n).lexically_normal().string();
    for (const auto& c : chain)
      if (c == path) throw CaseError(pos(file, where) + ": key 'include': '" + n + "' includes itself (through " + chain.back() + ")");
    if (chain.size() > 8) throw CaseError(pos(file, where) + ": key 'include': nested more than 8 deep");
    std::error_code ec;   // the non-throwing form: a name too long for the file system is a missing file too
    if (!std::filesystem::is_regular_file(path, ec))
      throw CaseError(pos(file, where) + ": key 'include': expected a file relative to " + file + ": " + path +
                      (ec ? " cannot be read (" + ec.message() + ")" : " does not exist"));
    toml::table sub = parse_file(path);
    chain.push_back(path);
    expand(sub, path, chain);
    chain.pop_back();
    merge_tables(merged, std::move(sub));
  }
  merge_tables(merged, std::move(root));
  root = std::move(merged);
}
}  // namespace

void expand_includes(toml::table& root, const std::string& file) {
  std::vector<std::string> chain{std::filesystem::path(file).lexically_normal().string()};
  expand(root, file, chain);
}

TableReader::TableReader(const toml::table& t, std::string file, std::string where)
    : t_(t), file_(std::move(file)), where_(std::move(where)) {}

bool TableReader::has(const std::string& key) const { return t_.contains(key); }

const toml::node* TableReader::get(const std::string& key) {
  used_.insert(key);
  return t_.get(key);
}

std::string TableReader::location(const std::string& key) const {
  const toml::node* n = t_.get(key);
  return pos(file_, n ? n->source() : t_.source());
}

void TableReader::fail(const std::string& key, const std::string& expected) const {
  std::ostringstream os;
  os << location(key) << ": [" << where_ << "] key '" << key << "': expected " << expected;
  if (const toml::node* n = t_.get(key)) {
    os << " (got " << got_text(*n) << ")";
  } else {
    os << " (missing)";
  }
  throw CaseError(os.str());
}

double TableReader::number(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) fail(key, "a number");
  if (auto d = n->value<double>()) {
    if (!std::isfinite(*d)) fail(key, "a finite number");
    return *d;
  }
  fail(key, "a number");
}

double TableReader::number(const std::string& key, double def) { return has(key) ? number(key) : (used_.insert(key), def); }

double TableReader::positive(const std::string& key) {
  double v = number(key);
  if (!(v > 0)) fail(key, "a number > 0");
  return v;
}
double TableReader::positive(const std::string& key, double def) { return has(key) ? positive(key) : (used_.insert(key), def); }
double TableReader::non_negative(const std::string& key, double def) {
  double v = number(key, def);
  if (!(v >= 0)) fail(key, "a number >= 0");
  return v;
}

long long TableReader::integer(const std::string& key, long long def) {
  const toml::node* n = get(key);
  if (!n) return def;
  if (auto i = n->value_exact<int64_t>()) return *i;
  fail(key, "an integer");
}

bool TableReader::boolean(const std::string& key, bool def) {
  const toml::node* n = get(key);
  if (!n) return def;
  if (auto b = n->value_exact<bool>()) return *b;
  fail(key, "true or false");
}

std::string TableReader::string(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) fail(key, "a string");
  if (auto s = n->value_exact<std::string>()) return *s;
  fail(key, "a string");
}
std::string TableReader::string(const std::string& key, const std::string& def) {
  return has(key) ? string(key) : (used_.insert(key), def);
}

dem::Vec3 TableReader::vec3(const std::string& key) {
  const toml::node* n = get(key);
  const toml::array* a = n ? n->as_array() : nullptr;
  if (!a || a->size() != 3) fail(key, "an array of 3 numbers [x, y, z]");
  dem::Vec3 v;
  for (int k = 0; k < 3; ++k) {
    auto d = (*a)[k].value<double>();
    if (!d || !std::isfinite(*d)) fail(key, "an array of 3 finite numbers [x, y, z]");
    v[k] = *d;
  }
  return v;
}
dem::Vec3 TableReader::vec3(const std::string& key, const dem::Vec3& def) {
  return has(key) ? vec3(key) : (used_.insert(key), def);
}

std::array<bool, 3> TableReader::bool3(const std::string& key, const std::array<bool, 3>& def) {
  if (!has(key)) {
    used_.insert(key);
    return def;
  }
  const toml::node* n = get(key);
  const toml::array* a = n ? n->as_array() : nullptr;
  if (!a || a->size() != 3) fail(key, "an array of 3 booleans [x, y, z]");
  std::array<bool, 3> v{};
  for (int k = 0; k < 3; ++k) {
    auto b = (*a)[k].value<bool>();
    if (!b || !(*a)[k].is_boolean()) fail(key, "an array of 3 booleans [x, y, z]");
    v[k] = *b;
  }
  return v;
}

int TableReader::integer_in(const std::string& key, long long def, long long lo, long long hi, const std::string& what) {
  const long long v = integer(key, def);
  if (v < lo || v > hi)
    fail(key, "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]" + (what.empty() ? std::string() : " (" + what + ")"));
  return static_cast<int>(v);
}

std::vector<double> TableReader::numbers(const std::string& key, const std::vector<double>& def) {
  const toml::node* n = get(key);
  if (!n) return def;
  std::vector<double> out;
  if (auto d = n->value<double>()) {
    out.push_back(*d);
  } else if (const toml::array* a = n->as_array()) {
    for (const auto& e : *a) {
      auto d2 = e.value<double>();
      if (!d2 || !std::isfinite(*d2)) fail(key, "a number or an array of finite numbers");
      out.push_back(*d2);
    }
  } else {
    fail(key, "a number or an array of numbers");
  }
  return out;
}

std::vector<std::string> TableReader::strings(const std::string& key, const std::vector<std::string>& def) {
  const toml::node* n = get(key);
  if (!n) return def;
  std::vector<std::string> out;
  if (auto s = n->value<std::string>()) {
    out.push_back(*s);
  } else if (const toml::array* a = n->as_array()) {
    for (const auto& e : *a) {
      auto s2 = e.value<std::string>();
      if (!s2) fail(key, "a string or an array of strings");
      out.push_back(*s2);
    }
  } else {
    fail(key, "a string or an array of strings");
  }
  return out;
}

const toml::table* TableReader::subtable(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) return nullptr;
  if (const toml::table* t = n->as_table()) return t;
  fail(key, "a table");
}

const toml::array* TableReader::array_of_tables(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) return nullptr;
  const toml::array* a = n->as_array();
  if (!a || !a->is_array_of_tables()) fail(key, "an array of tables ([[" + key + "]])");
  return a;
}

void TableReader::finish() const {
  for (const auto& [k, v] : t_) {
    std::string key(k.str());
    if (!used_.count(key)) {
      std::ostringstream os;
      os << pos(file_, v.source()) << ": [" << where_ << "] unknown key '" << key << "'";
      throw CaseError(os.str());
    }
  }
}

}  // namespace trench::cases
