#include "tool/mesh_syntax.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string_view>
#include <vector>

#include "tool/mesh.hpp"

namespace tool {
namespace {

bool ends_with_ci(const std::string& s, const char* suffix) {
  const std::size_t n = std::strlen(suffix);
  if (s.size() < n) return false;
  for (std::size_t i = 0; i < n; ++i) {
    char c = s[s.size() - n + i];
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    if (c != suffix[i]) return false;
  }
  return true;
}

// A token as the user would read it in an error message (cut, and bytes outside printable ASCII
// shown as \xNN).
std::string shown(std::string_view t) {
  std::string out;
  for (std::size_t i = 0; i < t.size() && i < 40; ++i) {
    const unsigned char c = static_cast<unsigned char>(t[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  if (t.size() > 40) out += "...";
  return out;
}

// A decimal number as assimp's reader takes it: [+-] digits [. digits] [e [+-] digits] (or .digits).
// Returns false when the token is not one.
bool decimal(std::string_view t, double& v) {
  std::size_t i = 0;
  const std::size_t n = t.size();
  if (i < n && (t[i] == '+' || t[i] == '-')) ++i;
  std::size_t digits = 0;
  while (i < n && t[i] >= '0' && t[i] <= '9') ++i, ++digits;
  if (i < n && t[i] == '.') {
    ++i;
    while (i < n && t[i] >= '0' && t[i] <= '9') ++i, ++digits;
  }
  if (digits == 0) return false;
  if (i < n && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < n && (t[i] == '+' || t[i] == '-')) ++i;
    std::size_t exp_digits = 0;
    while (i < n && t[i] >= '0' && t[i] <= '9') ++i, ++exp_digits;
    if (exp_digits == 0) return false;
  }
  if (i != n) return false;
  const std::string s(t);
  v = std::strtod(s.c_str(), nullptr);
  return true;
}

// nan, inf or infinity, signed or not, in any case.
bool non_finite_word(std::string_view t) {
  if (!t.empty() && (t[0] == '+' || t[0] == '-')) t.remove_prefix(1);
  std::string w;
  for (char c : t) w += static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  return w == "nan" || w == "inf" || w == "infinity";
}

struct Lines {
  const std::string& path;
  const std::string& text;
  std::size_t pos = 0;
  int number = 0;
  std::vector<std::string_view> tokens;

  [[noreturn]] void fail(const std::string& what) const {
    throw MeshError(path + ": line " + std::to_string(number) + ": " + what);
  }

  // The next line's whitespace-separated tokens (an OBJ comment cut off when `comments`); false at
  // the end of the file. Control characters other than tab (and CR before LF) are refused.
  bool next(bool comments) {
    tokens.clear();
    if (pos >= text.size()) return false;
    ++number;
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string_view line(text.data() + pos, end - pos);
    pos = end + 1;
    std::size_t i = 0;
    while (i < line.size()) {
      const unsigned char c = static_cast<unsigned char>(line[i]);
      // blanks are space and tab; a carriage return only ends a line (CR LF): assimp ends a line
      // at \r and \f too, so inside a line they would make the two readers disagree
      if (c == ' ' || c == '\t' || (c == '\r' && i + 1 == line.size())) {
        ++i;
        continue;
      }
      if (c < 0x20 || c == 0x7f) {
        fail("unexpected control character \\x" + shown(std::string_view(line.data() + i, 1)).substr(2) +
             "; expected text");
      }
      if (comments && c == '#') break;
      const std::size_t start = i;
      while (i < line.size()) {
        const unsigned char d = static_cast<unsigned char>(line[i]);
        if (d == ' ' || d == '\t' || (d == '\r' && i + 1 == line.size())) break;
        if (d < 0x20 || d == 0x7f)
          fail("unexpected control character; expected text");
        if (comments && d == '#') break;
        ++i;
      }
      tokens.emplace_back(line.data() + start, i - start);
    }
    return true;
  }

  // Tokens [from, from + count) as coordinates: finite decimals within single precision.
  void numbers(std::size_t from, std::size_t count, const char* what) const {
    for (std::size_t k = from; k < from + count; ++k) {
      double v = 0;
      if (non_finite_word(tokens[k]))
        fail(std::string(what) + ": non-finite coordinate '" + shown(tokens[k]) + "'; expected finite numbers");
      if (!decimal(tokens[k], v)) fail(std::string(what) + ": '" + shown(tokens[k]) + "' is not a number; expected a decimal number");
      if (!std::isfinite(v) || std::fabs(v) > FLT_MAX)
        fail(std::string(what) + ": non-finite coordinate '" + shown(tokens[k]) +
             "' (beyond single precision, which the mesh is read in); expected finite numbers");
    }
  }
};

// ---------------------------------------------------------------------------------------- STL

// The facet count of a binary STL's header (bytes 80-83; little-endian on every platform we build
// for); the file is 84 + 50 x that many bytes long. Needs text.size() >= 84.
std::uint32_t stl_header_count(const std::string& text) {
  std::uint32_t n = 0;
  std::memcpy(&n, text.data() + 80, 4);
  return n;
}

bool binary_stl(const std::string& text) {
  return text.size() >= 84 && 84 + 50 * static_cast<std::uint64_t>(stl_header_count(text)) == text.size();
}

void check_ascii_stl(Lines& in) {
  // next non-empty line
  auto line = [&](bool at_end_ok) {
    while (in.next(false))
      if (!in.tokens.empty()) return true;
    if (!at_end_ok) {
      ++in.number;
      in.fail("the file ends here; expected 'endsolid' to close the solid");
    }
    return false;
  };
  auto expect = [&](std::initializer_list<const char*> words, const char* expected) {
    line(false);
    bool ok = in.tokens.size() == words.size();
    std::size_t k = 0;
    for (const char* w : words) ok = ok && in.tokens[k++] == w;
    if (!ok) in.fail("expected '" + std::string(expected) + "', got '" + shown(in.tokens[0]) + (in.tokens.size() > 1 ? " ..." : "") + "'");
  };
  int solids = 0;
  while (line(solids > 0)) {
    if (in.tokens[0] != "solid")
      in.fail(solids == 0 ? "expected 'solid' (an ASCII STL begins with it; a binary STL is 84 + 50 x (its facet count) bytes long)"
                          : "expected 'solid' or the end of the file after 'endsolid', got '" + shown(in.tokens[0]) + "'");
    ++solids;
    for (;;) {
      line(false);
      if (in.tokens[0] == "endsolid") break;
      if (in.tokens.size() != 5 || in.tokens[0] != "facet" || in.tokens[1] != "normal")
        in.fail("expected 'facet normal nx ny nz' or 'endsolid', got '" + shown(in.tokens[0]) + (in.tokens.size() > 1 ? " ..." : "") + "'");
      in.numbers(2, 3, "facet normal");
      expect({"outer", "loop"}, "outer loop");
      for (int v = 0; v < 3; ++v) {
        line(false);
        if (in.tokens.size() != 4 || in.tokens[0] != "vertex")
          in.fail("expected 'vertex x y z' (corner " + std::to_string(v + 1) + " of 3 of a facet), got '" +
                  shown(in.tokens[0]) + (in.tokens.size() > 1 ? " ..." : "") + "'");
        in.numbers(1, 3, "vertex");
      }
      expect({"endloop"}, "endloop (a facet has three vertices)");
      expect({"endfacet"}, "endfacet");
    }
  }
}

// ---------------------------------------------------------------------------------------- OBJ

// One reference "v", "v/vt", "v//vn" or "v/vt/vn" of an f, l or p statement.
void check_obj_ref(const Lines& in, std::string_view ref, std::size_t nv, std::size_t nvt, std::size_t nvn) {
  std::size_t part = 0, start = 0;
  const std::size_t counts[3] = {nv, nvt, nvn};
  const char* names[3] = {"vertex", "texture coordinate", "normal"};
  if (std::count(ref.begin(), ref.end(), '/') > 2)
    in.fail(std::string("'") + shown(ref) + "' has more than three parts; expected v, v/vt, v//vn or v/vt/vn");
  for (std::size_t i = 0; i <= ref.size(); ++i) {
    if (i < ref.size() && ref[i] != '/') continue;
    const std::string_view p = ref.substr(start, i - start);
    if (p.empty()) {
      if (part != 1 || i == ref.size())
        in.fail(std::string("'") + shown(ref) + "' has an empty index; expected v, v/vt, v//vn or v/vt/vn");
    } else {
      std::size_t k = 0;
      const bool neg = p[0] == '-';
      if (p[0] == '+' || neg) ++k;
      if (k == p.size() || p.size() - k > 9) in.fail(std::string("'") + shown(ref) + "': '" + shown(p) + "' is not an index; expected an integer");
      long v = 0;
      for (; k < p.size(); ++k) {
        if (p[k] < '0' || p[k] > '9') in.fail(std::string("'") + shown(ref) + "': '" + shown(p) + "' is not an index; expected an integer");
        v = v * 10 + (p[k] - '0');
      }
      if (v == 0) in.fail(std::string("'") + shown(ref) + "': index 0; OBJ indices start at 1 (or count back from -1)");
      if (static_cast<std::size_t>(v) > counts[part])
        in.fail(std::string("'") + shown(ref) + "' refers to " + names[part] + " " + (neg ? "-" : "") + std::to_string(v) + " of " +
                std::to_string(counts[part]) + " defined so far; expected an index in range");
    }
    ++part;
    start = i + 1;
  }
}

void check_obj(Lines& in) {
  std::size_t nv = 0, nvt = 0, nvn = 0;
  while (in.next(true)) {
    if (in.tokens.empty()) continue;
    const std::string_view kw = in.tokens[0];
    const std::size_t args = in.tokens.size() - 1;
    if (kw == "v") {
      if (args != 3 && args != 4 && args != 6) in.fail("'v' with " + std::to_string(args) + " numbers; expected x y z [w] or x y z r g b");
      in.numbers(1, args, "v");
      ++nv;
    } else if (kw == "vt" || kw == "vp") {
      if (args < 1 || args > 3) in.fail(std::string("'") + std::string(kw) + "' with " + std::to_string(args) + " numbers; expected 1 to 3");
      in.numbers(1, args, kw == "vt" ? "vt" : "vp");
      if (kw == "vt") ++nvt;
    } else if (kw == "vn") {
      if (args != 3) in.fail("'vn' with " + std::to_string(args) + " numbers; expected x y z");
      in.numbers(1, 3, "vn");
      ++nvn;
    } else if (kw == "f" || kw == "l" || kw == "p") {
      const std::size_t least = kw == "f" ? 3 : kw == "l" ? 2 : 1;
      if (args < least)
        in.fail(std::string("'") + std::string(kw) + "' with " + std::to_string(args) + " vertices; expected at least " + std::to_string(least));
      for (std::size_t k = 1; k <= args; ++k) check_obj_ref(in, in.tokens[k], nv, nvt, nvn);
    } else if (kw == "g" || kw == "o" || kw == "usemtl" || kw == "mtllib") {
      if (kw != "g" && args == 0) in.fail(std::string("'") + std::string(kw) + "' without a name; expected a name");
    } else if (kw == "s") {
      if (args != 1) in.fail("'s' with " + std::to_string(args) + " values; expected a smoothing group (a number or off)");
    } else if (!kw.empty() && kw.back() == '\\') {
      in.fail("a line continuation ('\\'); expected one statement a line");
    } else {
      in.fail("unsupported OBJ statement '" + shown(kw) +
              "'; expected v, vt, vn, vp, f, l, p, g, o, s, usemtl or mtllib (free-form geometry is not read)");
    }
    for (std::size_t k = 1; k < in.tokens.size(); ++k)
      if (in.tokens[k].back() == '\\' && k + 1 == in.tokens.size())
        in.fail("a line continuation ('\\'); expected one statement a line");
  }
}

}  // namespace

void check_mesh_syntax(const std::string& path, const std::string& text) {
  Lines in{path, text, 0, 0, {}};
  if (ends_with_ci(path, ".obj")) {
    check_obj(in);
  } else if (ends_with_ci(path, ".stl")) {
    if (binary_stl(text)) return;
    std::size_t first = text.find_first_not_of(" \t\r\n");
    if (first == std::string::npos || text.compare(first, 5, "solid") != 0) {
      std::string why = std::to_string(text.size()) + " bytes, ";
      if (text.size() < 84) {
        why += "too short for a binary STL (84 bytes at least)";
      } else {
        const std::uint32_t n = stl_header_count(text);
        why += "while a binary STL of the " + std::to_string(n) + " facets its header counts has 84 + 50 x " +
               std::to_string(n) + " = " + std::to_string(84 + 50 * static_cast<std::uint64_t>(n)) + " bytes";
      }
      throw MeshError(path + ": neither a binary STL (" + why + ") nor an ASCII STL (it does not begin with 'solid'); "
                      "expected a binary or ASCII STL");
    }
    check_ascii_stl(in);
  }
  // any other name is left to assimp, which picks a reader by the content
}

}  // namespace tool
