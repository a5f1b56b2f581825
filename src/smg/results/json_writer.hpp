#pragma once
// JSON documents written piece by piece. A document is described once, as calls on a sink
// (begin_object, key, value, end_object, …), and either streamed (JsonWriter: the bytes of
// nlohmann's dump(indent) of the same document, without ever holding it) or built in memory
// (JsonBuilder: the Json itself). Large arrays (a policy, per-class values) are streamed
// element by element; small parts may be given whole as a Json value.

#include <cstdint>
#include <ostream>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <fmt/format.h>

#include "smg/results/solution_json.hpp"

namespace smg {

/// Writes the document to `out` as Json::dump(indent) would (indent ≥ 0: pretty-printed).
class JsonWriter {
 public:
  JsonWriter(std::ostream& out, int indent);

  void begin_object();
  void end_object();
  void begin_array();
  void end_array();
  /// The key of the next value, inside an object.
  void key(std::string_view name);
  void value(const Json& v);
  void value(std::string_view v) { value(Json(v)); }
  void value(const std::string& v) { value(Json(v)); }
  void value(const char* v) { value(Json(v)); }
  void value(bool v) { scalar(v ? "true" : "false"); }
  void value(double v);
  template <class T, std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, bool>, int> = 0>
  void value(T v) {
    const fmt::format_int digits(v);
    scalar({digits.data(), digits.size()});
  }

 private:
  // Before a value or key: the separator and the indentation of its place.
  void place();
  void scalar(std::string_view text);
  void indent(std::size_t depth);

  std::ostream& out_;
  int indent_;
  struct Level {
    bool object, empty;
  };
  std::vector<Level> open_;
  bool after_key_ = false;
  std::string number_;  // reused for doubles
};

/// Builds the same document as a Json.
class JsonBuilder {
 public:
  void begin_object() { open(Json::object()); }
  void begin_array() { open(Json::array()); }
  void end_object() { stack_.pop_back(); }
  void end_array() { stack_.pop_back(); }
  void key(std::string_view name) { key_ = name; }
  template <class T>
  void value(const T& v) {
    insert(Json(v));
  }
  /// The document, once every object and array is closed.
  Json& result() { return root_; }

 private:
  Json* insert(Json v);
  void open(Json v) { stack_.push_back(insert(std::move(v))); }

  Json root_;
  std::vector<Json*> stack_;
  std::string key_;
};

/// Streams `values` as a JSON array.
template <class Sink, class Range>
void json_array(Sink& sink, const Range& values) {
  sink.begin_array();
  for (const auto& v : values) sink.value(v);
  sink.end_array();
}

}  // namespace smg
