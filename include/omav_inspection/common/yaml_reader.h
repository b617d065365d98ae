// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "omav_inspection/common/types.h"

namespace omav_inspection {

// Parses a YAML file; a missing or malformed file becomes std::invalid_argument("<what>: cannot read ...").
YAML::Node loadYamlFile(const std::string& path, const std::string& what);

// Overlays `overlay` onto `base` key by key (maps merge recursively, anything else replaces).
void mergeYamlInto(YAML::Node base, const YAML::Node& overlay);

// Resolves a name or a path: an existing path is returned as is, otherwise `<dir>/<name>.yaml`.
std::string resolveConfigPath(const std::string& name_or_path, const std::string& dir);

// The one way the core reads a configuration file. Values are looked up by dotted path
// ("odometry.onboard.yaw_drift_std_rad"); every missing or malformed key is collected instead of stopping at
// the first, so a broken file is reported in one std::invalid_argument naming the document and every key:
//   "vehicle model (config/vehicle.yaml): missing or malformed keys: body.mass_kg (missing or not a number); ..."
// A getter that fails records the problem and returns zero / empty, so a loader reads everything and ends
// with `return y.checked(params);`: every problem at once, then the struct's validate() refusal, prefixed
// the same way.
// Readers made by at() / element() share the problem list and prefix their paths, so a section loader
// reports full paths. The tree is only read (yaml-cpp's non-const operator[] would insert keys).
class YamlReader {
 public:
  // `what` names the document ("vehicle model"), `source` where it came from (a path; may be empty).
  YamlReader(const YAML::Node& root, std::string what, std::string source = "");
  // Loads `path` (std::invalid_argument if unreadable) and reads it with the path as source.
  static YamlReader fromFile(const std::string& path, const std::string& what);

  double number(const std::string& path);
  // A whole number in [min, max]; otherwise the problem "<path> (<rule>)" and 0 (nothing out of range is cast).
  std::int64_t integer(const std::string& path, std::int64_t min, std::int64_t max, const std::string& rule);
  std::optional<double> optionalNumber(const std::string& path);  // null (~) means "not set"; absent is a problem
  std::string text(const std::string& path);
  bool flag(const std::string& path);
  // Exactly `size` numbers.
  std::vector<double> numbers(const std::string& path, std::size_t size);
  Vector3 vector3(const std::string& path);
  Vector6 vector6(const std::string& path);

  bool has(const std::string& path) const;         // present (possibly null)
  YAML::Node node(const std::string& path) const;  // undefined if absent
  // A reader for the map at `path` (a section) or the `index`-th element of the list at `path`.
  YamlReader at(const std::string& path) const;
  YamlReader element(const std::string& path, std::size_t index) const;
  // Number of elements of the list at `path`; 0 if absent or null, a problem if not a list.
  std::size_t listSize(const std::string& path);

  // Records a problem at `path` (relative to this reader), e.g. "must be 'body' or 'tool'".
  void fail(const std::string& path, const std::string& problem);
  // A key of the map at `section` ("" = this reader's own map) that is not in `known` would be a setting silently
  // ignored: each is recorded as "<section>.<key> (unknown key (not read by the loader))". Absent or not a map:
  // nothing (the getters report it).
  void refuseUnknownKeys(const std::string& section, const std::vector<std::string>& known);
  bool ok() const { return problems_->empty(); }
  // Throws std::invalid_argument listing every problem, if there is one.
  void throwIfProblems() const;
  // Calls check() (a validate() that throws std::invalid_argument) and rethrows its refusal with the
  // document's source, so a bad value names its file as a missing key does: "vehicle model: x = 1 ..." becomes
  // "vehicle model (config/vehicle.yaml): x = 1 ...".
  template <typename F>
  void validated(F&& check) const {
    try {
      check();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(withContext(e.what()));
    }
  }
  // The end of a loader: throwIfProblems(), then value.validate() inside validated(), then the value.
  template <typename T>
  T checked(T value) const {
    throwIfProblems();
    validated([&] { value.validate(); });
    return value;
  }
  // "<what> (<source>)", or "<what>" without a source.
  std::string context() const;
  // `message` with its leading "<what>: " replaced by "<context>: " (or the context prepended).
  std::string withContext(const std::string& message) const;
  // The full dotted path of `path` below this reader.
  std::string fullPath(const std::string& path) const;

 private:
  struct Document {
    std::string what, source;
  };
  YamlReader(const YAML::Node& root, std::string prefix, std::shared_ptr<std::vector<std::string>> problems,
             std::shared_ptr<const Document> document);
  double fail(const std::string& path, const std::string& problem, double result);

  YAML::Node root_;
  std::string prefix_;  // "" or "section." / "list[3]."
  std::shared_ptr<std::vector<std::string>> problems_;
  std::shared_ptr<const Document> document_;
};

}  // namespace omav_inspection
