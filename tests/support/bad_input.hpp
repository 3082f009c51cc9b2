#pragma once
// Table-driven bad-input lists (issue #23): each entry changes a valid input and names what the
// one-line error must say: the file, the line or the key, and what was expected.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

namespace bad_input {

struct Entry {
  std::string what;       // the mistake, for the test's log
  std::string from, to;   // replace the first `from` of the valid text by `to` ("" from: append `to`)
  std::vector<std::string> says;   // every piece the message must contain (key, ":LINE:", expected)
};

// The valid text with the entry's change applied; REQUIREs that `from` occurs.
inline std::string apply(const std::string& good, const Entry& e) {
  if (e.from.empty()) return good + e.to;
  const auto pos = good.find(e.from);
  INFO("entry '" << e.what << "': '" << e.from << "' is not in the valid text");
  REQUIRE(pos != std::string::npos);
  std::string s = good;
  return s.replace(pos, e.from.size(), e.to);
}

// Checks one message: it names `file`, is one line, and contains every piece of the entry.
inline void check_message(const Entry& e, const std::string& file, const std::string& message) {
  INFO("entry: " << e.what);
  INFO("message: " << message);
  CHECK_FALSE(message.empty());   // empty: nothing was thrown
  CHECK(message.find(file) != std::string::npos);
  CHECK(message.find('\n') == std::string::npos);
  for (const auto& piece : e.says) CHECK(message.find(piece) != std::string::npos);
}

}  // namespace bad_input
