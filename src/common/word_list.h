#pragma once
// A list of words as a sentence part: "a", "a or b", "a, b or c" (help texts, messages).
#include <string>
#include <vector>

namespace focustune {

inline std::string or_list(const std::vector<std::string>& words) {
  std::string s;
  for (size_t i = 0; i < words.size(); ++i) s += (i == 0 ? "" : i + 1 == words.size() ? " or " : ", ") + words[i];
  return s;
}

}  // namespace focustune
