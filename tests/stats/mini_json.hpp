#pragma once
// A minimal JSON reader for the oracle files (objects, arrays, strings with the common
// escapes, numbers, true/false/null). Tests only; not a general parser.
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace efference::testing {

struct Json {
  enum class Type { null, boolean, number, string, array, object } type = Type::null;
  bool b = false;
  double num = 0;
  std::string str;
  std::vector<Json> arr;
  std::map<std::string, Json> obj;

  bool has(const std::string& k) const { return type == Type::object && obj.count(k); }
  const Json& operator[](const std::string& k) const;
  const Json& operator[](std::size_t i) const;
  bool is_null() const { return type == Type::null; }
  // A number, or the oracle's strings "NaN", "Infinity", "-Infinity".
  double number() const;
  std::vector<double> numbers() const;
};

Json parse_json(const std::string& text);

}  // namespace efference::testing
