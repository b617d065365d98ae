// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "omav_inspection/common/yaml_reader.h"
#include "test_helpers.h"

namespace omav_inspection {
namespace {

using test::near;
using test::refusal;
using test::sourcePath;

const char* kDocument = R"(
body:
  mass_kg: 4.75
  name: omav
  armed: true
  parked: false
  inertia: [0.1, 0.2, 0.3]
  wrench: [1, 2, 3, 4, 5, 6]
  pair: [7.5, -8]
  unset: ~
  nested: {deeper: {value: -2.5e-3}}
surfaces:
  - {name: board, friction: 0.3}
  - {name: block, friction: 0.8}
  - {name: vault}
empty_list: []
null_list: ~
scalar: 12
)";

YamlReader reader(const std::string& source = "config/test.yaml") {
  return YamlReader(YAML::Load(kDocument), "test doc", source);
}

// The message throwIfProblems() throws, "" if there is no problem.
std::string problems(const YamlReader& y) {
  return refusal([&] { y.throwIfProblems(); });
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// A file in the test's temporary directory holding `text`.
std::string writeTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(YamlReader, ReadsEveryKindOfValueByDottedPath) {
  YamlReader y = reader();
  EXPECT_EQ(y.number("body.mass_kg"), 4.75);
  EXPECT_EQ(y.number("body.nested.deeper.value"), -0.0025);
  EXPECT_EQ(y.number("scalar"), 12.0);
  EXPECT_EQ(y.text("body.name"), "omav");
  EXPECT_TRUE(y.flag("body.armed"));
  EXPECT_FALSE(y.flag("body.parked"));
  EXPECT_EQ(y.numbers("body.pair", 2), (std::vector<double>{7.5, -8.0}));
  EXPECT_TRUE(near(y.vector3("body.inertia"), Vector3(0.1, 0.2, 0.3), 0.0));
  EXPECT_TRUE(near(y.vector6("body.wrench"), test::wrench(1, 2, 3, 4, 5, 6), 0.0));
  EXPECT_TRUE(y.ok());
  EXPECT_EQ(problems(y), "");
}

TEST(YamlReader, HasAndNodeSeePresentKeysIncludingNull) {
  const YamlReader y = reader();
  EXPECT_TRUE(y.has("body.nested.deeper"));
  EXPECT_TRUE(y.has("body.unset"));  // present, even though null
  EXPECT_FALSE(y.has("body.absent"));
  EXPECT_FALSE(y.has("body.mass_kg.below_a_scalar"));
  EXPECT_FALSE(y.has("nowhere.at.all"));
  EXPECT_EQ(y.node("body.name").Scalar(), "omav");
  EXPECT_TRUE(y.node("body.unset").IsNull());
  EXPECT_FALSE(y.node("body.absent").IsDefined());
}

TEST(YamlReader, ReportsEveryProblemAtOnceWithDocumentAndSource) {
  YamlReader y = reader();
  EXPECT_EQ(y.number("body.missing"), 0.0);  // a failing getter returns zero / empty
  EXPECT_EQ(y.number("body.name"), 0.0);
  EXPECT_EQ(y.number("body.inertia"), 0.0);
  EXPECT_EQ(y.number("body.unset"), 0.0);
  EXPECT_EQ(y.text("body.nested"), "");
  EXPECT_FALSE(y.flag("body.name"));
  EXPECT_EQ(y.numbers("body.inertia", 2), (std::vector<double>{0.0, 0.0}));
  EXPECT_EQ(y.numbers("body.name", 1), (std::vector<double>{0.0}));
  EXPECT_TRUE(near(y.vector3("body.pair"), Vector3::Zero(), 0.0));
  EXPECT_TRUE(near(y.vector6("surfaces"), Vector6::Zero(), 0.0));  // 3 maps: wrong size
  EXPECT_EQ(y.number("body.mass_kg"), 4.75);                       // good keys still read
  EXPECT_FALSE(y.ok());
  const std::string msg = problems(y);
  EXPECT_EQ(msg.rfind("test doc (config/test.yaml): missing or malformed keys: ", 0), 0u) << msg;
  EXPECT_TRUE(contains(msg, " body.missing (missing or not a number);")) << msg;
  EXPECT_TRUE(contains(msg, " body.name (not a number: 'omav');")) << msg;
  EXPECT_TRUE(contains(msg, " body.inertia (missing or not a number);")) << msg;
  EXPECT_TRUE(contains(msg, " body.unset (missing or not a number);")) << msg;
  EXPECT_TRUE(contains(msg, " body.nested (missing or not a string);")) << msg;
  EXPECT_TRUE(contains(msg, " body.name (missing or not true/false);")) << msg;
  EXPECT_TRUE(contains(msg, " body.inertia (needs a list of 2 numbers);")) << msg;
  EXPECT_TRUE(contains(msg, " body.name (needs a list of 1 numbers);")) << msg;
  EXPECT_TRUE(contains(msg, " body.pair (needs a list of 3 numbers);")) << msg;
  EXPECT_TRUE(contains(msg, " surfaces (needs a list of 6 numbers);")) << msg;
  EXPECT_FALSE(contains(msg, "mass_kg")) << msg;
  EXPECT_EQ(std::count(msg.begin(), msg.end(), ';'), 10) << msg;  // one entry per failed getter
}

TEST(YamlReader, NonNumbersInsideAListAreAProblem) {
  YamlReader y(YAML::Load("v: [1, two, 3]\nw: [1, [2], 3]"), "test doc");
  EXPECT_TRUE(near(y.vector3("v"), Vector3::Zero(), 0.0));  // no partial result
  EXPECT_TRUE(near(y.vector3("w"), Vector3::Zero(), 0.0));
  const std::string msg = problems(y);
  // no source: the context is the document's name alone
  EXPECT_EQ(msg, "test doc: missing or malformed keys: v (list holds a non-number); w (list holds a non-number);");
}

TEST(YamlReader, SubReadersShareProblemsAndPrefixFullPaths) {
  YamlReader y = reader();
  YamlReader body = y.at("body");
  YamlReader deeper = body.at("nested").at("deeper");
  EXPECT_EQ(deeper.number("value"), -0.0025);
  EXPECT_EQ(body.text("name"), "omav");
  EXPECT_EQ(deeper.fullPath("value"), "body.nested.deeper.value");
  EXPECT_TRUE(y.ok());
  EXPECT_EQ(deeper.number("gone"), 0.0);
  EXPECT_FALSE(y.ok());  // the parent sees the child's problem
  EXPECT_FALSE(body.ok());

  YamlReader second = y.element("surfaces", 1);
  EXPECT_EQ(second.fullPath("friction"), "surfaces[1].friction");
  EXPECT_EQ(second.text("name"), "block");
  EXPECT_EQ(second.number("friction"), 0.8);
  EXPECT_EQ(y.element("surfaces", 2).number("friction"), 0.0);  // key missing in the element
  EXPECT_EQ(y.element("surfaces", 7).text("name"), "");         // beyond the list
  EXPECT_EQ(y.at("absent_section").number("x"), 0.0);
  y.at("scalar");  // not a map
  y.at("body").fail("mode", "must be 'body' or 'tool'");

  const std::string msg = problems(second);  // any reader throws the shared list
  EXPECT_EQ(msg, problems(y));
  EXPECT_EQ(
      msg,
      "test doc (config/test.yaml): missing or malformed keys: body.nested.deeper.gone (missing or not a number);"
      " surfaces[2].friction (missing or not a number); surfaces[7].name (missing or not a string);"
      " absent_section.x (missing or not a number); scalar (must be a map); body.mode (must be 'body' or 'tool');");
}

TEST(YamlReader, OptionalNumberNullIsUnsetAbsentIsAProblem) {
  YamlReader y = reader();
  EXPECT_EQ(y.optionalNumber("body.unset"), std::nullopt);
  EXPECT_EQ(y.optionalNumber("body.mass_kg"), std::optional<double>(4.75));
  EXPECT_TRUE(y.ok());
  const std::optional<double> absent = y.optionalNumber("body.absent");
  ASSERT_TRUE(absent.has_value());  // a problem, reported like a missing number
  EXPECT_EQ(*absent, 0.0);
  y.optionalNumber("body.name");
  EXPECT_EQ(problems(y),
            "test doc (config/test.yaml): missing or malformed keys: body.absent (missing or not a number);"
            " body.name (not a number: 'omav');");
}

TEST(YamlReader, ListSize) {
  YamlReader y = reader();
  EXPECT_EQ(y.listSize("surfaces"), 3u);
  EXPECT_EQ(y.listSize("body.inertia"), 3u);
  EXPECT_EQ(y.listSize("empty_list"), 0u);
  EXPECT_EQ(y.listSize("null_list"), 0u);
  EXPECT_EQ(y.listSize("absent_list"), 0u);
  EXPECT_TRUE(y.ok());
  EXPECT_EQ(y.listSize("body"), 0u);
  EXPECT_EQ(y.at("body").listSize("name"), 0u);
  EXPECT_EQ(
      problems(y),
      "test doc (config/test.yaml): missing or malformed keys: body (must be a list); body.name (must be a list);");
}

TEST(YamlReader, ReadingNeverInsertsKeys) {
  const YAML::Node root = YAML::Load(kDocument);
  const std::string before = YAML::Dump(root);
  YamlReader y(root, "test doc");
  y.number("body.absent.deeper");
  y.at("new_section").number("x");
  y.element("new_list", 3).text("name");
  y.optionalNumber("body.other");
  EXPECT_FALSE(y.has("new_section"));
  EXPECT_EQ(YAML::Dump(root), before);
}

TEST(YamlReader, ValidatedPrefixesTheRefusalWithTheFile) {
  const YamlReader y = reader("config/vehicle.yaml");
  EXPECT_EQ(y.context(), "test doc (config/vehicle.yaml)");
  // the refusal's own "<what>: " is replaced by the context
  EXPECT_EQ(refusal([&] { y.validated([] { throw std::invalid_argument("test doc: x = 1 is invalid"); }); }),
            "test doc (config/vehicle.yaml): x = 1 is invalid");
  // another prefix is kept behind the context
  EXPECT_EQ(refusal([&] { y.validated([] { throw std::invalid_argument("allocator: x = 1 is invalid"); }); }),
            "test doc (config/vehicle.yaml): allocator: x = 1 is invalid");
  EXPECT_EQ(refusal([&] { y.validated([] {}); }), "");
  const YamlReader no_source = reader("");
  EXPECT_EQ(no_source.context(), "test doc");
  EXPECT_EQ(no_source.withContext("test doc: y = 2"), "test doc: y = 2");
  EXPECT_EQ(no_source.withContext("y = 2"), "test doc: y = 2");
  // only std::invalid_argument is rewritten
  EXPECT_THROW(y.validated([] { throw std::runtime_error("other"); }), std::runtime_error);
}

TEST(YamlReader, LoadYamlFileErrorsNameTheDocumentAndPath) {
  const std::string missing = ::testing::TempDir() + "omav_yaml_reader_no_such_file.yaml";
  const std::string msg = refusal([&] { loadYamlFile(missing, "plant params"); });
  EXPECT_EQ(msg.rfind("plant params: cannot read '" + missing + "': ", 0), 0u) << msg;
  const std::string broken = writeTemp("omav_yaml_reader_broken.yaml", "a: [1, 2\nb: {c: 3\n");
  const std::string bad = refusal([&] { loadYamlFile(broken, "scene"); });
  EXPECT_EQ(bad.rfind("scene: cannot read '" + broken + "': ", 0), 0u) << bad;
  EXPECT_EQ(refusal([&] { YamlReader::fromFile(missing, "vehicle model"); }).rfind("vehicle model: cannot read", 0),
            0u);

  const std::string good = writeTemp("omav_yaml_reader_good.yaml", "a: {b: 2.5}\n");
  EXPECT_EQ(loadYamlFile(good, "x")["a"]["b"].as<double>(), 2.5);
  YamlReader y = YamlReader::fromFile(good, "good doc");
  EXPECT_EQ(y.number("a.b"), 2.5);
  EXPECT_EQ(y.context(), "good doc (" + good + ")");  // the path is the source
  y.number("a.c");
  EXPECT_EQ(problems(y), "good doc (" + good + "): missing or malformed keys: a.c (missing or not a number);");
}

TEST(YamlReader, MergeOverlaysMapsRecursivelyAndReplacesTheRest) {
  YAML::Node base = YAML::Load("a: {b: 1, c: 2, n: {p: 1, q: 2}}\nd: 3\ne: [1, 2, 3]\nm: {k: 1}\n");
  YAML::Node overlay = YAML::Load("a: {b: 10, x: 5, n: {q: 20}}\nd: {z: 1}\ne: [7]\nm: 4\nf: new\n");
  mergeYamlInto(base, overlay);
  EXPECT_EQ(base["a"]["b"].as<double>(), 10.0);  // overridden
  EXPECT_EQ(base["a"]["c"].as<double>(), 2.0);   // kept
  EXPECT_EQ(base["a"]["x"].as<double>(), 5.0);   // added
  EXPECT_EQ(base["a"]["n"]["p"].as<double>(), 1.0);
  EXPECT_EQ(base["a"]["n"]["q"].as<double>(), 20.0);
  ASSERT_TRUE(base["d"].IsMap());  // a scalar replaced by a map
  EXPECT_EQ(base["d"]["z"].as<double>(), 1.0);
  ASSERT_TRUE(base["e"].IsSequence());  // lists replace, they do not merge
  ASSERT_EQ(base["e"].size(), 1u);
  EXPECT_EQ(base["e"][0].as<double>(), 7.0);
  EXPECT_EQ(base["m"].as<double>(), 4.0);  // a map replaced by a scalar
  EXPECT_EQ(base["f"].as<std::string>(), "new");
  // a key that is not a name is refused as such (not a YAML::TypedBadConversion)
  EXPECT_THROW(mergeYamlInto(base, YAML::Load("{? [a, b] : 1}")), std::invalid_argument);
  EXPECT_EQ(base.size(), 5u);
  overlay["a"]["x"] = 99;  // the merge copied: the overlay stays independent
  overlay["e"][0] = 99;
  EXPECT_EQ(base["a"]["x"].as<double>(), 5.0);
  EXPECT_EQ(base["e"][0].as<double>(), 7.0);
}

TEST(YamlReader, ResolveConfigPath) {
  const std::string plant = sourcePath("config/plant.yaml");
  EXPECT_EQ(resolveConfigPath(plant, "/elsewhere"), plant);  // an existing path is returned as is
  EXPECT_EQ(resolveConfigPath("whiteboard", sourcePath("config/scenes")), sourcePath("config/scenes/whiteboard.yaml"));
  EXPECT_EQ(resolveConfigPath("no_such_scene", "/dir"), "/dir/no_such_scene.yaml");
}

// Numbers parse strictly (issue 8): a quoted "5" is a string in YAML, and "90junk" is not 90.
TEST(YamlReader, QuotedOrTrailingTextIsNotANumber) {
  YamlReader y(YAML::Load("{a: '5', b: \"1e3\", c: 90junk, d: 5, e: -1.5e-3}"), "doc", "d.yaml");
  y.number("a");
  y.number("b");
  y.number("c");
  EXPECT_DOUBLE_EQ(y.number("d"), 5.0);
  EXPECT_DOUBLE_EQ(y.number("e"), -1.5e-3);
  const std::string what = refusal([&] { y.throwIfProblems(); });
  EXPECT_NE(what.find("a (a quoted string, not a number: '5')"), std::string::npos) << what;
  EXPECT_NE(what.find("b (a quoted string, not a number: '1e3')"), std::string::npos) << what;
  EXPECT_NE(what.find("c (not a number: '90junk')"), std::string::npos) << what;
  EXPECT_EQ(what.find(" d ("), std::string::npos) << what;
}

}  // namespace
}  // namespace omav_inspection
