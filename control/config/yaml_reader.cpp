#include "control/config/yaml_reader.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <system_error>

namespace teleloco {
namespace {

std::string quoted(const std::string& s) { return "'" + s + "'"; }

/// The scalar's text as the file spells it (for "got …").
std::string spelling(const YAML::Node& node) {
  if (node.IsScalar()) return quoted(node.Scalar());
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a mapping";
  return "nothing";
}

/// An integer literal: decimal with an optional sign, or hexadecimal as 0x….
bool parseIntegerLiteral(const std::string& text, std::int64_t& out) {
  const char* first = text.data();
  const char* last = text.data() + text.size();
  bool negative = false;
  if (first != last && (*first == '-' || *first == '+')) {
    negative = *first == '-';
    ++first;
  }
  int base = 10;
  if (last - first > 2 && first[0] == '0' && (first[1] == 'x' || first[1] == 'X')) {
    base = 16;
    first += 2;
  }
  if (first == last || *first == '-' || *first == '+') return false;
  std::uint64_t magnitude = 0;
  const auto [end, error] = std::from_chars(first, last, magnitude, base);
  if (error != std::errc() || end != last) return false;
  if (magnitude > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) return false;
  out = negative ? -static_cast<std::int64_t>(magnitude) : static_cast<std::int64_t>(magnitude);
  return true;
}

bool isIpv4(const std::string& s) {
  int parts = 0;
  std::size_t at = 0;
  while (parts < 4) {
    std::size_t digits = 0;
    int value = 0;
    while (at < s.size() && s[at] >= '0' && s[at] <= '9' && digits < 4) {
      value = value * 10 + (s[at] - '0');
      ++at;
      ++digits;
    }
    if (digits == 0 || digits > 3 || value > 255) return false;
    if (digits > 1 && s[at - digits] == '0') return false;  // 010: octal to some parsers
    ++parts;
    if (parts < 4) {
      if (at >= s.size() || s[at] != '.') return false;
      ++at;
    }
  }
  return at == s.size();
}

}  // namespace

bool Range::contains(double v) const {
  const bool above = min_open ? v > min : v >= min;
  const bool below = max_open ? v < max : v <= max;
  return above && below;  // false for NaN
}

std::string Range::describe() const {
  return std::string(min_open ? "(" : "[") + formatNumber(min) + ", " + formatNumber(max) + (max_open ? ")" : "]");
}

std::string formatNumber(double v) {
  std::array<char, 64> text{};
  const auto result = std::to_chars(text.data(), text.data() + text.size(), v);
  return std::string(text.data(), result.ptr);
}

YamlReader::YamlReader(std::string source, std::string folder)
    : source_(std::move(source)), folder_(folder.empty() ? "." : std::move(folder)) {}

void YamlReader::fail(const std::string& key, const std::string& what) const {
  throw ConfigError(key.empty() ? source_ + ": " + what : source_ + ": " + key + ": " + what);
}

YAML::Node YamlReader::parse(const std::string& text) const {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    if (e.mark.is_null()) fail("", "not valid YAML: " + e.msg);
    fail("line " + std::to_string(e.mark.line + 1) + ", column " + std::to_string(e.mark.column + 1),
         "not valid YAML: " + e.msg);
  }
}

std::string YamlReader::readFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open the configuration file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string YamlReader::folderOf(const std::string& path) {
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  return folder.empty() ? "." : folder.string();
}

std::string YamlReader::child(const std::string& key, const std::string& name) {
  return key.empty() ? name : key + "." + name;
}

std::string YamlReader::item(const std::string& key, std::size_t index) {
  return key + "[" + std::to_string(index) + "]";
}

void YamlReader::onlyKeys(const YAML::Node& node, const std::string& key,
                          const std::set<std::string>& allowed) const {
  if (!node.IsMap()) fail(key, "expected a mapping, got " + spelling(node));
  std::set<std::string> seen;
  for (const auto& entry : node) {
    if (!entry.first.IsScalar()) fail(key, "a key must be a name, got " + spelling(entry.first));
    const std::string name = entry.first.Scalar();
    if (allowed.count(name) == 0) fail(child(key, name), "unknown key");
    if (!seen.insert(name).second) fail(child(key, name), "given twice");
  }
}

YAML::Node YamlReader::required(const YAML::Node& node, const std::string& name, const std::string& key) const {
  const YAML::Node value = node[name];
  if (!value) fail(key, "missing");
  return value;
}

double YamlReader::number(const YAML::Node& node, const std::string& key) const {
  if (!node.IsScalar()) fail(key, "expected a number, got " + spelling(node));
  double v = 0.0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    std::int64_t i = 0;  // yaml-cpp reads no hexadecimal doubles
    if (!parseIntegerLiteral(node.Scalar(), i)) fail(key, quoted(node.Scalar()) + " is not a number");
    v = static_cast<double>(i);
  }
  if (!std::isfinite(v)) fail(key, "must be finite, got " + quoted(node.Scalar()));
  return v;
}

double YamlReader::number(const YAML::Node& node, const std::string& key, const Range& range,
                          const std::string& unit) const {
  const double v = number(node, key);
  if (!range.contains(v)) {
    fail(key, "must be in " + range.describe() + (unit.empty() ? "" : " " + unit) + ", got " + formatNumber(v));
  }
  return v;
}

int YamlReader::integer(const YAML::Node& node, const std::string& key) const {
  return static_cast<int>(
      integer(node, key, std::numeric_limits<int>::min(), std::numeric_limits<int>::max(), ""));
}

std::int64_t YamlReader::integer(const YAML::Node& node, const std::string& key, std::int64_t min,
                                 std::int64_t max, const std::string& unit) const {
  if (!node.IsScalar()) fail(key, "expected an integer, got " + spelling(node));
  std::int64_t v = 0;
  if (!parseIntegerLiteral(node.Scalar(), v)) {
    const double d = number(node, key);  // 64.0 is an integer too
    if (d != std::floor(d) || std::fabs(d) > 9.0e15) fail(key, "expected an integer, got " + quoted(node.Scalar()));
    v = static_cast<std::int64_t>(d);
  }
  if (v < min || v > max) {
    fail(key, "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "]" +
                  (unit.empty() ? "" : " " + unit) + ", got " + std::to_string(v));
  }
  return v;
}

std::int64_t YamlReader::milliseconds(const YAML::Node& node, const std::string& key, const Range& range_ms) const {
  return std::llround(number(node, key, range_ms, "ms") * 1e6);
}

std::string YamlReader::string(const YAML::Node& node, const std::string& key) const {
  if (!node.IsScalar()) fail(key, "expected a string, got " + spelling(node));
  if (node.Scalar().empty()) fail(key, "must not be empty");
  return node.Scalar();
}

bool YamlReader::boolean(const YAML::Node& node, const std::string& key) const {
  if (node.IsScalar()) {
    const std::string& s = node.Scalar();
    if (s == "true" || s == "True" || s == "TRUE") return true;
    if (s == "false" || s == "False" || s == "FALSE") return false;
  }
  fail(key, "expected true or false, got " + spelling(node));
}

std::size_t YamlReader::choice(const YAML::Node& node, const std::string& key,
                               const std::vector<std::string>& names) const {
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  if (node.IsScalar()) {
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (node.Scalar() == names[i]) return i;
    }
  }
  fail(key, spelling(node) + " is not one of " + list);
}

std::string YamlReader::ipv4(const YAML::Node& node, const std::string& key) const {
  const std::string s = string(node, key);
  if (!isIpv4(s)) fail(key, quoted(s) + " is not an IPv4 address (a.b.c.d, each 0 to 255)");
  return s;
}

std::uint16_t YamlReader::port(const YAML::Node& node, const std::string& key, bool ephemeral) const {
  if (!ephemeral && node.IsScalar() && node.Scalar() == "0") {
    fail(key, "must be in [1, 65535] (no ephemeral port 0 here: the other side must know it), got 0");
  }
  return static_cast<std::uint16_t>(integer(node, key, ephemeral ? 0 : 1, 65535, ""));
}

std::vector<double> YamlReader::numbers(const YAML::Node& node, const std::string& key, std::size_t count,
                                        const Range& range, const std::string& unit) const {
  if (!node.IsSequence() || node.size() != count) {
    fail(key, "expected a list of " + std::to_string(count) + " numbers, got " +
                  (node.IsSequence() ? std::to_string(node.size()) : spelling(node)));
  }
  std::vector<double> v(count);
  for (std::size_t i = 0; i < count; ++i) v[i] = number(node[i], item(key, i), range, unit);
  return v;
}

std::vector<std::int64_t> YamlReader::integers(const YAML::Node& node, const std::string& key, std::size_t count,
                                               std::int64_t min, std::int64_t max, const std::string& unit) const {
  if (!node.IsSequence() || node.size() != count) {
    fail(key, "expected a list of " + std::to_string(count) + " integers, got " +
                  (node.IsSequence() ? std::to_string(node.size()) : spelling(node)));
  }
  std::vector<std::int64_t> v(count);
  for (std::size_t i = 0; i < count; ++i) v[i] = integer(node[i], item(key, i), min, max, unit);
  return v;
}

VecN YamlReader::joints(const YAML::Node& node, const std::string& key) const {
  if (!node.IsSequence() || node.size() != kDof) {
    fail(key, "expected a list of " + std::to_string(kDof) + " numbers");
  }
  VecN v;
  for (int i = 0; i < kDof; ++i) {
    v(i) = number(node[static_cast<std::size_t>(i)], item(key, static_cast<std::size_t>(i)));
  }
  return v;
}

std::string YamlReader::path(const YAML::Node& node, const std::string& key) const {
  namespace fs = std::filesystem;
  const std::string written = string(node, key);
  fs::path p(written);
  if (p.is_relative()) p = fs::path(folder_) / p;
  std::error_code error;
  const fs::path absolute = fs::absolute(p, error);
  if (!error) p = absolute;
  p = p.lexically_normal();
  if (!fs::exists(p, error)) fail(key, quoted(written) + " does not exist (looked for " + p.string() + ")");
  if (!fs::is_regular_file(p, error)) fail(key, quoted(written) + " is not a file (" + p.string() + ")");
  return p.string();
}

// --- YamlSection

YamlSection::YamlSection(const YamlReader& reader, const YAML::Node& node, std::string key,
                         const std::set<std::string>& allowed)
    : reader_(reader), node_(node), key_(std::move(key)) {
  if (present()) reader_.onlyKeys(node_, key_, allowed);
}

YamlSection YamlSection::section(const std::string& name, const std::set<std::string>& allowed) const {
  return YamlSection(reader_, has(name) ? node(name) : YAML::Node(), key(name), allowed);
}

bool YamlSection::has(const std::string& name) const {
  if (!present()) return false;
  const YAML::Node child = node_[name];
  return child.IsDefined();
}

YAML::Node YamlSection::node(const std::string& name) const {
  const YAML::Node child = node_[name];
  return child;
}

void YamlSection::fail(const std::string& name, const std::string& what) const { reader_.fail(key(name), what); }

void YamlSection::require(const std::string& name, const std::string& why) const {
  if (!has(name)) fail(name, why.empty() ? "missing" : "missing (" + why + ")");
}

bool YamlSection::number(const std::string& name, double& out, const Range& range, const std::string& unit) const {
  if (!has(name)) return false;
  out = reader_.number(node(name), key(name), range, unit);
  return true;
}

bool YamlSection::milliseconds(const std::string& name, std::int64_t& out_ns, const Range& range_ms) const {
  if (!has(name)) return false;
  out_ns = reader_.milliseconds(node(name), key(name), range_ms);
  return true;
}

bool YamlSection::millisecondsAsSeconds(const std::string& name, double& out_s, const Range& range_ms) const {
  if (!has(name)) return false;
  out_s = reader_.number(node(name), key(name), range_ms, "ms") * 1e-3;
  return true;
}

bool YamlSection::string(const std::string& name, std::string& out) const {
  if (!has(name)) return false;
  out = reader_.string(node(name), key(name));
  return true;
}

bool YamlSection::boolean(const std::string& name, bool& out) const {
  if (!has(name)) return false;
  out = reader_.boolean(node(name), key(name));
  return true;
}

bool YamlSection::ipv4(const std::string& name, std::string& out) const {
  if (!has(name)) return false;
  out = reader_.ipv4(node(name), key(name));
  return true;
}

bool YamlSection::port(const std::string& name, std::uint16_t& out, bool ephemeral) const {
  if (!has(name)) return false;
  out = reader_.port(node(name), key(name), ephemeral);
  return true;
}

bool YamlSection::path(const std::string& name, std::string& out) const {
  if (!has(name)) return false;
  out = reader_.path(node(name), key(name));
  return true;
}

}  // namespace teleloco
