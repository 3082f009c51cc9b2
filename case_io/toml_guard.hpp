#pragma once
// A check of TOML text before it reaches toml++ (issue #23, found by tests/fuzz/): Debian 12's
// toml++ 3.3.0 reaches TOML_UNREACHABLE (undefined behaviour) when its whitespace test meets
// some non-ASCII code points (U+00A1..U+0499, U+2D0E..U+3107) where it expects a token
// (upstream marzer/tomlplusplus#190 and #295, fixed after 3.3.0). Outside strings and comments
// no non-ASCII character is valid TOML, so refusing them there is what a correct parser does;
// the one valid place the bug also reaches, the first character after a line-ending backslash
// in a multi-line basic string, is refused too, with its own message.
//
// got_text (below) prints the refused value of a reader's message.
//
// Header-only so that every reader of TOML (case_io/case_reader.cpp, diagnosis/recording.cpp, the
// derived case texts of validate) uses the same check without a new link dependency.
#include <cctype>
#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>
#include <type_traits>

#include <toml++/toml.h>

namespace trench_toml {

// "" when the text may go to toml++, else "LINE:COL: what was found and expected".
inline std::string guard(std::string_view s) {
  enum class St { Normal, Comment, Basic, Literal, MlBasic, MlLiteral };
  St st = St::Normal;
  bool trim = false;   // in a multi-line basic string, after a line-ending backslash
  bool bare = false;      // in a bare key or value (Normal state)
  bool bare_key = false;  // ... and it holds only the characters of bare keys and '.'
  bool key_ctx = true;    // a key may start here (not after '=' until the line or inline table ends)
  std::string brackets;   // the open '[' and '{' outside strings
  std::size_t line = 1, col = 1;
  auto where = [&] { return std::to_string(line) + ":" + std::to_string(col) + ": "; };
  auto code_point = [&](std::size_t i) {
    // the UTF-8 sequence at i as U+XXXX (or the byte, when it is not a valid lead byte)
    const unsigned char c = static_cast<unsigned char>(s[i]);
    unsigned cp = c;
    std::size_t len = c >= 0xF0 ? 4 : c >= 0xE0 ? 3 : c >= 0xC0 ? 2 : 1;
    if (len > 1 && i + len <= s.size()) {
      cp = c & (0x7F >> len);
      for (std::size_t k = 1; k < len; ++k) cp = (cp << 6) | (static_cast<unsigned char>(s[i + k]) & 0x3F);
    }
    char b[16];
    std::snprintf(b, sizeof b, len > 1 ? "U+%04X" : "byte 0x%02X", cp);
    return std::string(b);
  };
  auto starts = [&](std::size_t i, std::string_view t) { return s.substr(i, t.size()) == t; };
  std::size_t i = s.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;   // a UTF-8 byte-order mark (toml++ skips it)
  const std::size_t text_start = i;
  // a quote may open a string only where a key or a value starts: after a line start, white space,
  // '=', '[', ',', '{' or '.' (a quote glued to a bare value, as in 9'd, is invalid TOML; the
  // fuzzer found that this guard then took the rest for a string toml++ does not see)
  auto opens_string = [&](std::size_t k) {
    if (k == text_start) return true;
    const char p = s[k - 1];
    return p == '\n' || p == '\r' || p == ' ' || p == '\t' || p == '=' || p == '[' || p == ',' || p == '{' || p == '.';
  };
  // toml++ 3.3.0 tests the character after a backslash in a basic string with its whitespace test
  // (the same UB for non-ASCII code points); no TOML escape is non-ASCII
  auto bad_escape = [&](std::size_t k) {
    return k + 1 < s.size() && static_cast<unsigned char>(s[k + 1]) >= 0x80;
  };
  auto escape_error = [&](std::size_t k) {
    return where() + "TOML syntax error: a backslash before character " + code_point(k + 1) +
           " in a string (expected an escape: \\b \\t \\n \\f \\r \\\" \\\\ \\uXXXX \\UXXXXXXXX)";
  };
  for (; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    std::size_t adv = 1;
    switch (st) {
      case St::Normal: {
        // In a bare key or value (digits, a date, true, a bare key ...) toml++ reads on to the next
        // value terminator and tests each character with its whitespace test: a quote, '[' or '{'
        // there is part of the token, not the start of a string or a table (the fuzzer found
        // 0333-8{"8<U+023F>, where this guard took '{"' for a string and toml++ did not). The one
        // quote a bare token may hold is a quoted part of a dotted key (a."b"), in key position.
        const bool quote = c == '"' || c == '\'';
        if (bare) {
          // toml++'s value terminators; '=' ends a bare key but not a bare value (the fuzzer found
          // 1pU.a="\\p<U+FDFF>, read by toml++ as one value up to the space)
          if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == ',' || c == ']' || c == '}' || c == '#' ||
              (c == '=' && key_ctx)) {
            bare = false;
          } else if (quote && key_ctx && bare_key && s[i - 1] == '.') {
            bare = false;
          } else {
            if (c >= 0x80)
              return where() + "TOML syntax error: character " + code_point(i) +
                     " outside a string or comment (expected ASCII there: keys, values, brackets)";
            if (quote)
              return where() + "TOML syntax error: a quote inside a bare " + (key_ctx ? "key" : "value") +
                     " (expected a string to start after '=', '[', ',', '{', a space or, in a dotted key, '.')";
            bare_key = bare_key && (std::isalnum(c) || c == '_' || c == '-' || c == '.');
            break;
          }
        }
        if (c >= 0x80)
          return where() + "TOML syntax error: character " + code_point(i) +
                 " outside a string or comment (expected ASCII there: keys, values, brackets)";
        if (quote && !opens_string(i))
          return where() + "TOML syntax error: a quote right after '" + std::string(1, s[i - 1]) +
                 "' (expected a string to start a key or a value, after '=', '[', ',', '{', '.' or a space)";
        if (c == '#') st = St::Comment;
        else if (starts(i, "\"\"\"")) st = St::MlBasic, adv = 3;
        else if (starts(i, "'''")) st = St::MlLiteral, adv = 3;
        else if (c == '"') st = St::Basic;
        else if (c == '\'') st = St::Literal;
        else if (c == '\n') key_ctx = key_ctx || brackets.empty();
        else if (c == '=') key_ctx = false;
        else if (c == '{') brackets.push_back('{'), key_ctx = true;
        else if (c == '[') brackets.push_back('[');
        else if (c == ']' || c == '}') {
          if (!brackets.empty()) brackets.pop_back();
          key_ctx = brackets.empty() && c == ']' ? key_ctx : false;   // a table header's ']' keeps key position
        } else if (c == ',') key_ctx = !brackets.empty() && brackets.back() == '{';
        else if (c != ' ' && c != '\t' && c != '\r' && c != '.')
          bare = true, bare_key = std::isalnum(c) || c == '_' || c == '-';
        break;
      }
      case St::Comment:
        if (c == '\n') st = St::Normal;
        break;
      case St::Basic:
        if (c == '\\' && bad_escape(i)) return escape_error(i);
        if (c == '\\' && i + 1 < s.size() && s[i + 1] != '\n') adv = 2;
        else if (c == '"' || c == '\n') st = St::Normal;
        break;
      case St::Literal:
        if (c == '\'' || c == '\n') st = St::Normal;
        break;
      case St::MlBasic:
        if (trim) {
          if (c == ' ' || c == '\t' || c == '\n' || c == '\r') break;
          trim = false;
          if (c >= 0x80)
            return where() + "TOML text: character " + code_point(i) +
                   " right after a line-ending backslash in a multi-line string (expected ASCII there: "
                   "this toml++ version cannot read it safely)";
        }
        if (c == '\\' && bad_escape(i)) return escape_error(i);
        if (c == '\\') {
          std::size_t j = i + 1;
          while (j < s.size() && (s[j] == ' ' || s[j] == '\t' || s[j] == '\r')) ++j;
          if (j < s.size() && s[j] == '\n') {
            trim = true, adv = j - i;
          } else if (j > i + 1 && j < s.size() && static_cast<unsigned char>(s[j]) >= 0x80) {
            // toml++ takes a backslash and white space for a line-ending backslash and tests the
            // character after the white space with its whitespace test (the fuzzer found it)
            return where() + "TOML syntax error: a backslash and white space before character " + code_point(j) +
                   " in a multi-line string (expected a line end after a line-ending backslash)";
          } else {
            adv = 2;
          }
        } else if (starts(i, "\"\"\"")) {
          st = St::Normal, adv = 3;
          while (adv < 5 && i + adv < s.size() && s[i + adv] == '"') ++adv;   // quotes before the closing three
        }
        break;
      case St::MlLiteral:
        if (starts(i, "'''")) {
          st = St::Normal, adv = 3;
          while (adv < 5 && i + adv < s.size() && s[i + adv] == '\'') ++adv;
        }
        break;
    }
    for (std::size_t k = 0; k < adv && i < s.size(); ++k, ++i) {
      if (s[i] == '\n') {
        ++line;
        col = 1;
      } else if ((static_cast<unsigned char>(s[i]) & 0xC0) != 0x80) {
        ++col;
      }
    }
  }
  return "";
}

// The "(got ...)" text of a refused value, on one line. Arrays and tables are not printed through
// toml++'s formatter: its column estimate converts log10 of an array element below 0.1 to size_t,
// undefined behaviour the fuzzer found (toml++ 3.3.0, toml_formatter.inl:94), and a table would
// span lines. Values are printed by toml++ one at a time (strings quoted and escaped).
inline std::string got_text(const toml::node& n, int depth = 0) {
  if (const toml::array* a = n.as_array()) {
    if (depth > 2) return "[...]";
    std::string s = "[";
    std::size_t k = 0;
    for (const auto& e : *a) {
      if (k) s += ", ";
      if (++k > 8) {
        s += "...";
        break;
      }
      s += got_text(e, depth + 1);
    }
    return s + "]";
  }
  if (n.is_table()) return "a table";
  std::ostringstream v;
  n.visit([&v](const auto& x) {
    using T = std::remove_cvref_t<decltype(x)>;
    if constexpr (!std::is_same_v<T, toml::table> && !std::is_same_v<T, toml::array>) v << x;
  });
  std::string s = v.str();
  if (s.size() > 80) s = s.substr(0, 77) + "...";
  return s;
}

}  // namespace trench_toml
