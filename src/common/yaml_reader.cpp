// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/common/yaml_reader.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace omav_inspection {
namespace {

// Const lookup of a dotted path: never inserts keys into the tree.
YAML::Node find(const YAML::Node& root, const std::string& path) {
  YAML::Node n = root;
  std::stringstream ss(path);
  for (std::string key; std::getline(ss, key, '.');) {
    if (!n.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node& parent = n;
    const YAML::Node child = parent[key];
    if (!child) return YAML::Node(YAML::NodeType::Undefined);
    n.reset(child);
  }
  return n;
}

}  // namespace

YAML::Node loadYamlFile(const std::string& path, const std::string& what) {
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(what + ": cannot read '" + path + "': " + e.what());
  }
}

void mergeYamlInto(YAML::Node base, const YAML::Node& overlay) {
  for (const auto& kv : overlay) {
    if (!kv.first.IsScalar()) throw std::invalid_argument("merging YAML: a key that is not a name");
    const std::string key = kv.first.Scalar();
    if (kv.second.IsMap() && base[key] && base[key].IsMap()) {
      mergeYamlInto(base[key], kv.second);
    } else {
      base[key] = YAML::Clone(kv.second);
    }
  }
}

std::string resolveConfigPath(const std::string& name_or_path, const std::string& dir) {
  if (std::ifstream(name_or_path).good()) return name_or_path;
  return dir + "/" + name_or_path + ".yaml";
}

YamlReader::YamlReader(const YAML::Node& root, std::string what, std::string source)
    : root_(root),
      problems_(std::make_shared<std::vector<std::string>>()),
      document_(std::make_shared<const Document>(Document{std::move(what), std::move(source)})) {}

YamlReader::YamlReader(const YAML::Node& root, std::string prefix, std::shared_ptr<std::vector<std::string>> problems,
                       std::shared_ptr<const Document> document)
    : root_(root), prefix_(std::move(prefix)), problems_(std::move(problems)), document_(std::move(document)) {}

YamlReader YamlReader::fromFile(const std::string& path, const std::string& what) {
  return YamlReader(loadYamlFile(path, what), what, path);
}

std::string YamlReader::context() const {
  return document_->source.empty() ? document_->what : document_->what + " (" + document_->source + ")";
}

std::string YamlReader::withContext(const std::string& message) const {
  const std::string own = document_->what + ": ";
  if (message.compare(0, own.size(), own) == 0) return context() + ": " + message.substr(own.size());
  return context() + ": " + message;
}

std::string YamlReader::fullPath(const std::string& path) const { return prefix_ + path; }

void YamlReader::fail(const std::string& path, const std::string& problem) {
  problems_->push_back(fullPath(path) + " (" + problem + ")");
}

double YamlReader::fail(const std::string& path, const std::string& problem, double result) {
  fail(path, problem);
  return result;
}

bool YamlReader::has(const std::string& path) const { return find(root_, path).IsDefined(); }

YAML::Node YamlReader::node(const std::string& path) const { return find(root_, path); }

void YamlReader::refuseUnknownKeys(const std::string& section, const std::vector<std::string>& known) {
  const YAML::Node block = find(root_, section);
  if (!block.IsMap()) return;
  for (const auto& kv : block) {
    const std::string key = kv.first.as<std::string>("");
    if (std::find(known.begin(), known.end(), key) == known.end())
      fail(section.empty() ? key : section + "." + key, "unknown key (not read by the loader)");
  }
}

double YamlReader::number(const std::string& path) {
  const YAML::Node n = find(root_, path);
  if (!n.IsDefined() || !n.IsScalar()) return fail(path, "missing or not a number", 0.0);
  if (n.Tag() == "!") return fail(path, "a quoted string, not a number: '" + n.Scalar() + "'", 0.0);  // "5"
  double value = 0.0;
  if (!YAML::convert<double>::decode(n, value)) return fail(path, "not a number: '" + n.Scalar() + "'", 0.0);
  return value;
}

std::int64_t YamlReader::integer(const std::string& path, std::int64_t min, std::int64_t max, const std::string& rule) {
  const std::size_t before = problems_->size();
  const double v = number(path);
  if (problems_->size() != before) return 0;  // number() said why
  if (!(v >= static_cast<double>(min) && v <= static_cast<double>(max) && v == std::floor(v))) {
    fail(path, rule);
    return 0;
  }
  return static_cast<std::int64_t>(v);
}

std::optional<double> YamlReader::optionalNumber(const std::string& path) {
  const YAML::Node n = find(root_, path);
  if (n.IsDefined() && n.IsNull()) return std::nullopt;
  return number(path);
}

std::string YamlReader::text(const std::string& path) {
  const YAML::Node n = find(root_, path);
  if (!n.IsDefined() || !n.IsScalar()) {
    fail(path, "missing or not a string");
    return "";
  }
  return n.Scalar();
}

bool YamlReader::flag(const std::string& path) {
  const YAML::Node n = find(root_, path);
  bool value = false;
  if (!n.IsDefined() || !n.IsScalar() || !YAML::convert<bool>::decode(n, value)) {
    fail(path, "missing or not true/false");
    return false;
  }
  return value;
}

std::vector<double> YamlReader::numbers(const std::string& path, std::size_t size) {
  const YAML::Node n = find(root_, path);
  std::vector<double> out(size, 0.0);
  if (!n.IsDefined() || !n.IsSequence() || n.size() != size) {
    fail(path, "needs a list of " + std::to_string(size) + " numbers");
    return out;
  }
  for (std::size_t i = 0; i < size; ++i) {
    if (!n[i].IsScalar() || !YAML::convert<double>::decode(n[i], out[i])) {
      fail(path, "list holds a non-number");
      return std::vector<double>(size, 0.0);
    }
  }
  return out;
}

Vector3 YamlReader::vector3(const std::string& path) {
  const std::vector<double> v = numbers(path, 3);
  return Vector3(v[0], v[1], v[2]);
}

Vector6 YamlReader::vector6(const std::string& path) {
  const std::vector<double> v = numbers(path, 6);
  Vector6 out;
  for (int i = 0; i < 6; ++i) out[i] = v[static_cast<std::size_t>(i)];
  return out;
}

YamlReader YamlReader::at(const std::string& path) const {
  const YAML::Node n = find(root_, path);
  if (n.IsDefined() && !n.IsMap()) problems_->push_back(fullPath(path) + " (must be a map)");
  return YamlReader(n.IsMap() ? n : YAML::Node(YAML::NodeType::Undefined), fullPath(path) + ".", problems_, document_);
}

YamlReader YamlReader::element(const std::string& path, std::size_t index) const {
  const YAML::Node list = find(root_, path);
  YAML::Node n(YAML::NodeType::Undefined);
  if (list.IsSequence() && index < list.size()) n.reset(list[index]);
  return YamlReader(n, fullPath(path) + "[" + std::to_string(index) + "].", problems_, document_);
}

std::size_t YamlReader::listSize(const std::string& path) {
  const YAML::Node n = find(root_, path);
  if (!n.IsDefined() || n.IsNull()) return 0;
  if (!n.IsSequence()) {
    fail(path, "must be a list");
    return 0;
  }
  return n.size();
}

void YamlReader::throwIfProblems() const {
  if (problems_->empty()) return;
  std::string msg = context() + ": missing or malformed keys:";
  for (const auto& p : *problems_) msg += " " + p + ";";
  throw std::invalid_argument(msg);
}

}  // namespace omav_inspection
