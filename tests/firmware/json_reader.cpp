#include "tests/firmware/json_reader.h"

#include <charconv>
#include <stdexcept>

namespace teleloco::test {
namespace {

class Parser {
 public:
  explicit Parser(std::string_view text) : text_(text) {}

  JsonValue document() {
    JsonValue value = parseValue();
    skipSpace();
    if (pos_ != text_.size()) fail("trailing characters");
    return value;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("JSON: " + what + " at offset " + std::to_string(pos_));
  }

  void skipSpace() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' ||
                                   text_[pos_] == '\n' || text_[pos_] == '\r')) {
      ++pos_;
    }
  }

  bool consume(char c) {
    skipSpace();
    if (pos_ < text_.size() && text_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }

  void expect(char c) {
    if (!consume(c)) fail(std::string("expected '") + c + "'");
  }

  JsonValue parseValue() {
    skipSpace();
    if (consume('{')) return parseObject();
    if (consume('[')) return parseArray();
    if (text_.substr(pos_, 4) == "null") {
      pos_ += 4;
      return {};
    }
    return parseNumber();
  }

  JsonValue parseObject() {
    JsonValue value;
    value.kind = JsonValue::Kind::kObject;
    if (consume('}')) return value;
    do {
      value.keys.push_back(parseKey());
      expect(':');
      value.items.push_back(parseValue());
    } while (consume(','));
    expect('}');
    return value;
  }

  JsonValue parseArray() {
    JsonValue value;
    value.kind = JsonValue::Kind::kArray;
    if (consume(']')) return value;
    do {
      value.items.push_back(parseValue());
    } while (consume(','));
    expect(']');
    return value;
  }

  std::string parseKey() {
    expect('"');
    const std::size_t end = text_.find_first_of("\"\\", pos_);
    if (end == std::string_view::npos || text_[end] != '"') fail("unsupported key");
    std::string key(text_.substr(pos_, end - pos_));
    pos_ = end + 1;
    return key;
  }

  JsonValue parseNumber() {
    // JSON's number grammar is a subset of what from_chars accepts, apart from a leading '+',
    // 'inf' and 'nan', which are excluded here.
    const std::size_t end = text_.find_first_not_of("+-0123456789.eE", pos_);
    const std::string_view digits = text_.substr(pos_, end - pos_);
    if (digits.empty() || digits.front() == '+') fail("expected a value");
    JsonValue value;
    value.kind = JsonValue::Kind::kNumber;
    const auto [stop, error] =
        std::from_chars(digits.data(), digits.data() + digits.size(), value.number);
    if (error != std::errc() || stop != digits.data() + digits.size()) fail("bad number");
    pos_ += digits.size();
    return value;
  }

  std::string_view text_;
  std::size_t pos_ = 0;
};

}  // namespace

const JsonValue& JsonValue::at(std::string_view key) const {
  if (kind != Kind::kObject) throw std::runtime_error("JSON: not an object");
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (keys[i] == key) return items[i];
  }
  throw std::runtime_error("JSON: no key '" + std::string(key) + "'");
}

std::vector<double> JsonValue::numbers() const {
  if (kind != Kind::kArray) throw std::runtime_error("JSON: not an array");
  std::vector<double> values;
  for (const JsonValue& item : items) {
    if (item.kind != Kind::kNumber) throw std::runtime_error("JSON: not an array of numbers");
    values.push_back(item.number);
  }
  return values;
}

JsonValue parseJson(std::string_view text) { return Parser(text).document(); }

}  // namespace teleloco::test
