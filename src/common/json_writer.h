#pragma once
// A JSON object written key by key: the stats and metrics files scripts read (`map --json`,
// `eval --json`, `localize --json`). Non-finite numbers become null.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace focustune {

// A JSON number ("null" when not finite).
inline std::string json_number(double v, int significant_digits = 17) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", significant_digits, v);
  return buf;
}

// A JSON string: quotes and backslashes escaped, control characters as \uXXXX.
inline std::string json_string(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      q += buf;
      continue;
    }
    q += c;
  }
  return q + "\"";
}

// A one-line JSON array of values that are already JSON.
inline std::string json_array(const std::vector<std::string>& items) {
  std::string s = "[";
  for (size_t i = 0; i < items.size(); ++i) s += (i ? ", " : "") + items[i];
  return s + "]";
}

inline std::string json_number_array(const std::vector<double>& v, int significant_digits = 17) {
  std::vector<std::string> items;
  for (double x : v) items.push_back(json_number(x, significant_digits));
  return json_array(items);
}

class JsonObject {
 public:
  void number(const char* key, double v, int significant_digits = 17) {
    raw(key, json_number(v, significant_digits));
  }
  void integer(const char* key, uint64_t v) { raw(key, std::to_string(v)); }
  void boolean(const char* key, bool v) { raw(key, v ? "true" : "false"); }
  void numbers(const char* key, const std::vector<double>& v, int significant_digits = 17) {
    raw(key, json_number_array(v, significant_digits));
  }
  void integers(const char* key, const std::vector<uint64_t>& v) {
    std::vector<std::string> items;
    for (uint64_t x : v) items.push_back(std::to_string(x));
    raw(key, json_array(items));
  }
  void text(const char* key, const std::string& s) { raw(key, json_string(s)); }
  // A value that is already JSON (an array, a nested object).
  void json(const char* key, const std::string& value) { raw(key, value); }
  // The object, one key per line, with a trailing newline.
  std::string str() const { return "{\n" + body_ + "\n}\n"; }

 private:
  void raw(const char* key, const std::string& value) {
    if (!body_.empty()) body_ += ",\n";
    body_ += std::string("  \"") + key + "\": " + value;
  }
  std::string body_;
};

}  // namespace focustune
