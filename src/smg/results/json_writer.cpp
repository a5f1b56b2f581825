#include "smg/results/json_writer.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "smg/util/error.hpp"

namespace smg {

JsonWriter::JsonWriter(std::ostream& out, int indent) : out_(out), indent_(indent) {
  SMG_CHECK(indent >= 0, "indent {}", indent);
}

void JsonWriter::place() {
  if (after_key_) {
    after_key_ = false;
    return;
  }
  if (open_.empty()) return;
  Level& level = open_.back();
  out_ << (level.empty ? "\n" : ",\n");
  level.empty = false;
  indent(open_.size());
}

void JsonWriter::indent(std::size_t depth) {
  static constexpr std::string_view kSpaces = "                                                                ";
  for (std::size_t left = depth * static_cast<std::size_t>(indent_); left > 0;) {
    const std::size_t n = std::min(left, kSpaces.size());
    out_.write(kSpaces.data(), static_cast<std::streamsize>(n));
    left -= n;
  }
}

void JsonWriter::begin_object() {
  place();
  out_.put('{');
  open_.push_back({true, true});
}

void JsonWriter::begin_array() {
  place();
  out_.put('[');
  open_.push_back({false, true});
}

void JsonWriter::end_object() {
  SMG_CHECK(!open_.empty() && open_.back().object && !after_key_, "{}", "end_object outside an object");
  const bool empty = open_.back().empty;
  open_.pop_back();
  if (!empty) {
    out_.put('\n');
    indent(open_.size());
  }
  out_.put('}');
}

void JsonWriter::end_array() {
  SMG_CHECK(!open_.empty() && !open_.back().object, "{}", "end_array outside an array");
  const bool empty = open_.back().empty;
  open_.pop_back();
  if (!empty) {
    out_.put('\n');
    indent(open_.size());
  }
  out_.put(']');
}

void JsonWriter::key(std::string_view name) {
  SMG_CHECK(!open_.empty() && open_.back().object && !after_key_, "key \"{}\" outside an object", name);
  place();
  // Keys of plain characters as they are; others escaped as nlohmann escapes strings.
  if (std::all_of(name.begin(), name.end(), [](char c) { return c >= 0x20 && c < 0x7f && c != '"' && c != '\\'; }))
    out_ << '"' << name << "\": ";
  else
    out_ << Json(name).dump() << ": ";
  after_key_ = true;
}

void JsonWriter::scalar(std::string_view text) {
  place();
  out_ << text;
}

void JsonWriter::value(double v) {
  // nlohmann's own shortest round-trip form (dump_float), without a Json per number.
  if (!std::isfinite(v)) return scalar("null");
  std::array<char, 64> buffer;
  char* end = nlohmann::detail::to_chars(buffer.data(), buffer.data() + buffer.size(), v);
  scalar(std::string_view(buffer.data(), static_cast<std::size_t>(end - buffer.data())));
}

void JsonWriter::value(const Json& v) {
  // v.dump(indent) starts at depth 0: its later lines move right by the depth of its place.
  // Raw newlines occur only between elements (strings escape theirs).
  place();
  const std::string text = v.dump(indent_);
  std::size_t from = 0;
  for (std::size_t at; (at = text.find('\n', from)) != std::string::npos; from = at + 1) {
    out_.write(text.data() + from, static_cast<std::streamsize>(at + 1 - from));
    indent(open_.size());
  }
  out_.write(text.data() + from, static_cast<std::streamsize>(text.size() - from));
}

Json* JsonBuilder::insert(Json v) {
  if (stack_.empty()) {
    root_ = std::move(v);
    return &root_;
  }
  Json& parent = *stack_.back();
  if (parent.is_array()) {
    parent.push_back(std::move(v));
    return &parent.back();
  }
  Json& slot = parent[key_];
  slot = std::move(v);
  return &slot;
}

}  // namespace smg
