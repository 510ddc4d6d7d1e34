#pragma once
// A JSON object written key by key: the stats and metrics files scripts read (`map --json`,
// `eval --json`, `localize --json`). Non-finite numbers become null.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

namespace focustune {

class JsonObject {
 public:
  void number(const char* key, double v, int significant_digits = 17) {
    if (!std::isfinite(v)) return raw(key, "null");
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*g", significant_digits, v);
    raw(key, buf);
  }
  void integer(const char* key, uint64_t v) { raw(key, std::to_string(v)); }
  void text(const char* key, const std::string& s) {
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
    raw(key, q + "\"");
  }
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
