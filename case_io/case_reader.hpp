#pragma once
// Strict TOML case reading (DESIGN.md §6): unknown keys are errors, every error names the file,
// the line and column, the key and what was expected. Built on toml++.
#include <toml++/toml.h>

#include <optional>
#include <array>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/types.hpp"

namespace trench::cases {

struct CaseError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Parses a file; parse errors become CaseError with file:line:column.
toml::table parse_file(const std::string& path);

// A case file's bytes; CaseError "PATH: cannot open" when it cannot be read.
std::string read_text(const std::string& path);

// A top-level `include = "FILE"` (or a list; relative to `file`) merges those files under the
// table, in order and recursively: tables are merged key by key, any other value of the including
// file replaces the included one. Errors in included keys name the included file and line.
void expand_includes(toml::table& root, const std::string& file);

// Reads one table, remembering which keys were consumed; finish() rejects the rest.
class TableReader {
 public:
  TableReader(const toml::table& t, std::string file, std::string where);
  ~TableReader() = default;

  bool has(const std::string& key) const;
  double number(const std::string& key);                       // required
  double number(const std::string& key, double def);           // optional
  // number with a check: predicate text like "> 0" used in the message
  double positive(const std::string& key);
  double positive(const std::string& key, double def);
  double non_negative(const std::string& key, double def);
  long long integer(const std::string& key, long long def);
  // an integer in [lo, hi]; else fails with "an integer in [lo, hi] (what)" (no parentheses when what is empty)
  int integer_in(const std::string& key, long long def, long long lo, long long hi, const std::string& what = "");
  bool boolean(const std::string& key, bool def);
  std::string string(const std::string& key);
  std::string string(const std::string& key, const std::string& def);
  dem::Vec3 vec3(const std::string& key);
  dem::Vec3 vec3(const std::string& key, const dem::Vec3& def);
  std::array<bool, 3> bool3(const std::string& key, const std::array<bool, 3>& def);
  std::vector<double> numbers(const std::string& key, const std::vector<double>& def);
  std::vector<std::string> strings(const std::string& key, const std::vector<std::string>& def);   // a string or a list
  const toml::table* subtable(const std::string& key);
  const toml::array* array_of_tables(const std::string& key);
  void finish() const;   // throws on keys never asked for

  [[noreturn]] void fail(const std::string& key, const std::string& expected) const;
  std::string location(const std::string& key) const;
  const std::string& file() const { return file_; }
  const std::string& where() const { return where_; }

 private:
  const toml::node* get(const std::string& key);
  const toml::table& t_;
  std::string file_, where_;
  std::set<std::string> used_;
};

}  // namespace trench::cases
