#include "mini_json.hpp"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>

namespace efference::testing {
namespace {

struct Parser {
  const std::string& s;
  std::size_t i = 0;

  [[noreturn]] void fail(const std::string& what) {
    throw std::runtime_error("JSON: " + what + " at offset " + std::to_string(i));
  }
  void ws() {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\n' || s[i] == '\r' || s[i] == '\t')) ++i;
  }
  bool lit(const char* w) {
    const std::string t(w);
    if (s.compare(i, t.size(), t) == 0) {
      i += t.size();
      return true;
    }
    return false;
  }
  std::string string() {
    if (s[i] != '"') fail("expected string");
    ++i;
    std::string o;
    while (i < s.size() && s[i] != '"') {
      char c = s[i++];
      if (c == '\\') {
        if (i >= s.size()) fail("bad escape");
        const char e = s[i++];
        switch (e) {
          case 'n':
            o += '\n';
            break;
          case 't':
            o += '\t';
            break;
          case 'r':
            o += '\r';
            break;
          case 'b':
            o += '\b';
            break;
          case 'f':
            o += '\f';
            break;
          case 'u': {
            const unsigned cp = static_cast<unsigned>(std::stoul(s.substr(i, 4), nullptr, 16));
            i += 4;
            if (cp < 0x80)
              o += static_cast<char>(cp);
            else
              o += '?';  // the oracle's text fields are not compared
            break;
          }
          default:
            o += e;
        }
      } else {
        o += c;
      }
    }
    if (i >= s.size()) fail("unterminated string");
    ++i;
    return o;
  }
  Json value() {
    ws();
    if (i >= s.size()) fail("unexpected end");
    Json j;
    const char c = s[i];
    if (c == '{') {
      j.type = Json::Type::object;
      ++i;
      ws();
      if (s[i] == '}') {
        ++i;
        return j;
      }
      for (;;) {
        ws();
        std::string k = string();
        ws();
        if (s[i++] != ':') fail("expected ':'");
        j.obj[k] = value();
        ws();
        if (s[i] == ',') {
          ++i;
          continue;
        }
        if (s[i] == '}') {
          ++i;
          break;
        }
        fail("expected ',' or '}'");
      }
    } else if (c == '[') {
      j.type = Json::Type::array;
      ++i;
      ws();
      if (s[i] == ']') {
        ++i;
        return j;
      }
      for (;;) {
        j.arr.push_back(value());
        ws();
        if (s[i] == ',') {
          ++i;
          continue;
        }
        if (s[i] == ']') {
          ++i;
          break;
        }
        fail("expected ',' or ']'");
      }
    } else if (c == '"') {
      j.type = Json::Type::string;
      j.str = string();
    } else if (lit("null")) {
    } else if (lit("true")) {
      j.type = Json::Type::boolean;
      j.b = true;
    } else if (lit("false")) {
      j.type = Json::Type::boolean;
    } else {
      char* end = nullptr;
      j.num = std::strtod(s.c_str() + i, &end);
      if (end == s.c_str() + i) fail("bad value");
      i = static_cast<std::size_t>(end - s.c_str());
      j.type = Json::Type::number;
    }
    return j;
  }
};

}  // namespace

const Json& Json::operator[](const std::string& k) const {
  auto it = obj.find(k);
  if (type != Type::object || it == obj.end()) throw std::runtime_error("JSON: no key " + k);
  return it->second;
}

const Json& Json::operator[](std::size_t i) const {
  if (type != Type::array || i >= arr.size()) throw std::runtime_error("JSON: bad index");
  return arr[i];
}

double Json::number() const {
  if (type == Type::number) return num;
  if (type == Type::string) {
    if (str == "NaN") return std::numeric_limits<double>::quiet_NaN();
    if (str == "Infinity") return std::numeric_limits<double>::infinity();
    if (str == "-Infinity") return -std::numeric_limits<double>::infinity();
  }
  throw std::runtime_error("JSON: not a number");
}

std::vector<double> Json::numbers() const {
  std::vector<double> v;
  for (const Json& e : arr) v.push_back(e.number());
  return v;
}

Json parse_json(const std::string& text) {
  Parser p{text};
  Json j = p.value();
  p.ws();
  if (p.i != text.size()) p.fail("trailing characters");
  return j;
}

}  // namespace efference::testing
