#pragma once
/// @file yaml_reader.h
/// Start-up reading of YAML configuration (yaml-cpp) into plain structs, every value checked
/// where it is read. Every problem is a ConfigError "<file>: <key path>: <reason>", the key path
/// as a user would find it in the file (`base.nodes[2]`, `control.impedance.stiffness[6]`). An
/// unknown key is an error: a typo must never silently keep a default. Never call it per tick.
///
/// Two layers: YamlReader converts one node, given its full key path; YamlSection reads the
/// children of one mapping into struct fields, an absent optional key keeping the field's
/// default.

#include <yaml-cpp/yaml.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "control/config/config_error.h"
#include "control/model/types.h"

namespace teleloco {

/// An interval of allowed values; an open end says so in messages: "(0, 1]".
struct Range {
  double min = 0.0;
  double max = 0.0;
  bool min_open = false;
  bool max_open = false;

  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  /// (lo, hi]
  static Range aboveOpen(double lo, double hi) { return {lo, hi, true, false}; }
  /// (0, hi]: a positive quantity with an upper bound.
  static Range positive(double hi) { return {0.0, hi, true, false}; }

  bool contains(double v) const;
  std::string describe() const;  ///< "[1, 100]", "(0, 1]"
};

/// A number as messages print it: the shortest text that reads back the same.
std::string formatNumber(double v);

class YamlReader {
 public:
  /// source: the file as messages name it; folder: where its relative paths resolve.
  explicit YamlReader(std::string source, std::string folder = ".");

  const std::string& source() const { return source_; }
  const std::string& folder() const { return folder_; }

  /// Throws ConfigError("<source>: <key>: <what>"), or "<source>: <what>" for an empty key.
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;

  /// The document in text; a syntax error names the line and column ("<source>: line 3,
  /// column 7: not valid YAML: …").
  YAML::Node parse(const std::string& text) const;

  /// The whole file at path; ConfigError naming it if it cannot be read.
  static std::string readFile(const std::string& path);
  /// The folder a file's relative paths resolve against ("." for a bare file name).
  static std::string folderOf(const std::string& path);

  /// Key paths: child("base", "nodes") = "base.nodes" (child("", "x") = "x"); item("base.nodes",
  /// 2) = "base.nodes[2]".
  static std::string child(const std::string& key, const std::string& name);
  static std::string item(const std::string& key, std::size_t index);

  /// Requires a mapping whose keys are all in `allowed` (each at most once).
  void onlyKeys(const YAML::Node& node, const std::string& key, const std::set<std::string>& allowed) const;
  /// node[name], which must be present; key is its path.
  YAML::Node required(const YAML::Node& node, const std::string& name, const std::string& key) const;

  // One value each, given its node and its full key path.
  /// A finite number.
  double number(const YAML::Node& node, const std::string& key) const;
  /// A number in range: "must be in [min, max] unit, got X".
  double number(const YAML::Node& node, const std::string& key, const Range& range,
                const std::string& unit) const;
  /// An integer (decimal, or hex as 0x…) that fits an int.
  int integer(const YAML::Node& node, const std::string& key) const;
  /// An integer in [min, max].
  std::int64_t integer(const YAML::Node& node, const std::string& key, std::int64_t min, std::int64_t max,
                       const std::string& unit) const;
  /// A duration given in ms, in range_ms; returned in ns (rounded to the nearest).
  std::int64_t milliseconds(const YAML::Node& node, const std::string& key, const Range& range_ms) const;
  /// A non-empty string.
  std::string string(const YAML::Node& node, const std::string& key) const;
  /// true or false (not yes/no/on/off: YAML 1.2's core schema).
  bool boolean(const YAML::Node& node, const std::string& key) const;
  /// One of names; returns its index.
  std::size_t choice(const YAML::Node& node, const std::string& key, const std::vector<std::string>& names) const;
  /// A dotted-quad IPv4 address ("127.0.0.1"), returned as written.
  std::string ipv4(const YAML::Node& node, const std::string& key) const;
  /// A UDP or TCP port: 1–65535, or 0 (an ephemeral port) where ephemeral is true.
  std::uint16_t port(const YAML::Node& node, const std::string& key, bool ephemeral) const;
  /// Exactly count numbers, each in range (key[i] names a bad one).
  std::vector<double> numbers(const YAML::Node& node, const std::string& key, std::size_t count,
                              const Range& range, const std::string& unit) const;
  /// Exactly count integers, each in [min, max].
  std::vector<std::int64_t> integers(const YAML::Node& node, const std::string& key, std::size_t count,
                                     std::int64_t min, std::int64_t max, const std::string& unit) const;
  /// kDof finite numbers.
  VecN joints(const YAML::Node& node, const std::string& key) const;
  /// A path to an existing file, relative ones resolved against folder(); returned normalised.
  std::string path(const YAML::Node& node, const std::string& key) const;

 private:
  std::string source_;
  std::string folder_;
};

/// One mapping of a file at its key path, read into struct fields. Each reader is given the
/// child's name and the field: if the key is present its value is checked and stored (true
/// returned); if absent the field keeps its default (false). A section that is absent from the
/// file is empty (every key absent).
class YamlSection {
 public:
  /// The mapping at node (which may be absent), at path key; every key must be in allowed.
  YamlSection(const YamlReader& reader, const YAML::Node& node, std::string key,
              const std::set<std::string>& allowed);

  /// The sub-mapping name (empty if absent).
  YamlSection section(const std::string& name, const std::set<std::string>& allowed) const;

  const YamlReader& reader() const { return reader_; }
  bool present() const { return node_.IsDefined() && !node_.IsNull(); }
  bool has(const std::string& name) const;
  YAML::Node node(const std::string& name) const;
  /// The full key path of a child.
  std::string key(const std::string& name) const { return YamlReader::child(key_, name); }
  const std::string& key() const { return key_; }
  /// Fails at the child's key.
  [[noreturn]] void fail(const std::string& name, const std::string& what) const;
  /// The child must be present ("missing", with why if given).
  void require(const std::string& name, const std::string& why = "") const;

  bool number(const std::string& name, double& out, const Range& range, const std::string& unit) const;
  template <class Int>
  bool integer(const std::string& name, Int& out, std::int64_t min, std::int64_t max,
               const std::string& unit = "") const {
    if (!has(name)) return false;
    out = static_cast<Int>(reader_.integer(node(name), key(name), min, max, unit));
    return true;
  }
  /// A key ending in _ms into a field in ns.
  bool milliseconds(const std::string& name, std::int64_t& out_ns, const Range& range_ms) const;
  /// A quantity the struct holds in s, given in ms.
  bool millisecondsAsSeconds(const std::string& name, double& out_s, const Range& range_ms) const;
  bool string(const std::string& name, std::string& out) const;
  bool boolean(const std::string& name, bool& out) const;
  template <class T>
  bool choice(const std::string& name, T& out, std::initializer_list<std::pair<const char*, T>> options) const {
    if (!has(name)) return false;
    std::vector<std::string> names;
    for (const auto& o : options) names.emplace_back(o.first);
    out = (options.begin() + reader_.choice(node(name), key(name), names))->second;
    return true;
  }
  bool ipv4(const std::string& name, std::string& out) const;
  bool port(const std::string& name, std::uint16_t& out, bool ephemeral) const;
  /// A fixed-size vector (Eigen) or array of numbers.
  template <class Vector>
  bool vector(const std::string& name, Vector& out, const Range& range, const std::string& unit) const {
    if (!has(name)) return false;
    const std::vector<double> v =
        reader_.numbers(node(name), key(name), static_cast<std::size_t>(out.size()), range, unit);
    for (std::size_t i = 0; i < v.size(); ++i) out[static_cast<decltype(out.size())>(i)] = v[i];
    return true;
  }
  /// A fixed-size array of integers, each in [min, max].
  template <class Int, std::size_t N>
  bool integers(const std::string& name, std::array<Int, N>& out, std::int64_t min, std::int64_t max,
                const std::string& unit = "") const {
    if (!has(name)) return false;
    const std::vector<std::int64_t> v = reader_.integers(node(name), key(name), N, min, max, unit);
    for (std::size_t i = 0; i < N; ++i) out[i] = static_cast<Int>(v[i]);
    return true;
  }
  /// A path to an existing file, resolved against the file's folder.
  bool path(const std::string& name, std::string& out) const;

 private:
  const YamlReader& reader_;
  YAML::Node node_;
  std::string key_;
};

}  // namespace teleloco
