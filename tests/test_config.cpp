// Configuration errors name the file, the line and the key, and say what was expected.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include "Job.h"
#include "support/TempConfig.h"

using namespace vantage;
using namespace vantage::test;

namespace {

const char* kGood = R"(task: inspection
units: mm
scene:
  bodies:
    - {name: part, mesh: @DATA@/gmsh_lever.stl, role: workpiece}
features:
  - {name: p1, points: [[0, 0, 100]]}
  - {name: f3, face: 3, samples: 2}
probe:         {plugin: straight, params: {near: 0, far: .inf, radius: 0}}
accessibility: {plugin: discrete-gl, params: {resolution: 16, policy: center}}
cone:          {plugin: cubemap}
setup_cover:   {plugin: greedy}
output:        {dir: out, images: false}
)";

struct Failure {
  std::string message;
  int line = 0;
  std::string key;
  int exit = 0;
};

Failure runExpectingError(const std::string& text) {
  TempDir dir;
  const auto file = dir.write("c.yaml", text);
  app::RunOptions opt;
  opt.validateOnly = true;
  try {
    app::runConfig(file, host(), NullProgress::instance(), opt);
  } catch (const ConfigError& e) {
    return {e.what(), e.line(), e.key(), e.exitCode()};
  } catch (const Error& e) {
    return {e.what(), 0, "", e.exitCode()};
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return {};
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

TEST(Config, TheReferenceConfigValidates) {
  TempDir dir;
  app::RunOptions opt;
  opt.validateOnly = true;
  auto r = app::runConfig(dir.write("c.yaml", kGood), host(), NullProgress::instance(), opt);
  EXPECT_EQ(r.summary["features"], 2);
  EXPECT_EQ(r.summary["points"], 3);
}

TEST(Config, MisspelledParameterIsNamedWithItsLineAndASuggestion) {
  auto f = runExpectingError(replace(kGood, "resolution: 16", "resolutoin: 16"));
  EXPECT_EQ(f.line, 10);
  EXPECT_EQ(f.key, "accessibility.params.resolutoin");
  EXPECT_NE(f.message.find("did you mean 'resolution'"), std::string::npos) << f.message;
  EXPECT_NE(f.message.find("c.yaml:10"), std::string::npos) << f.message;
  EXPECT_EQ(f.exit, 3);
}

TEST(Config, UnknownTopLevelKey) {
  auto f = runExpectingError(replace(kGood, "units: mm", "unitz: mm"));
  EXPECT_EQ(f.line, 2);
  EXPECT_NE(f.message.find("did you mean 'units'"), std::string::npos) << f.message;
}

TEST(Config, WrongTypeAndOutOfRange) {
  auto a = runExpectingError(replace(kGood, "resolution: 16", "resolution: sixteen"));
  EXPECT_NE(a.message.find("expected an integer"), std::string::npos) << a.message;
  auto b = runExpectingError(replace(kGood, "resolution: 16", "resolution: 4"));
  EXPECT_NE(b.message.find("out of range"), std::string::npos) << b.message;
  EXPECT_NE(b.message.find("[8, 1024]"), std::string::npos) << b.message;
  auto c = runExpectingError(replace(kGood, "radius: 0", "radius: -1"));
  EXPECT_NE(c.message.find("out of range"), std::string::npos) << c.message;
  auto d = runExpectingError(replace(kGood, "policy: center", "policy: centre"));
  EXPECT_NE(d.message.find("did you mean 'center'"), std::string::npos) << d.message;
}

TEST(Config, NaNAndInfinityAreRefusedWhereTheyMakeNoSense) {
  auto a = runExpectingError(replace(kGood, "[[0, 0, 100]]", "[[0, .nan, 100]]"));
  EXPECT_NE(a.message.find("NaN"), std::string::npos) << a.message;
  EXPECT_EQ(a.line, 7);
  auto b = runExpectingError(replace(kGood, "radius: 0", "radius: .inf"));
  EXPECT_NE(b.message.find("infinity"), std::string::npos) << b.message;
}

TEST(Config, UnknownPluginListsTheAvailableOnes) {
  auto f = runExpectingError(replace(kGood, "plugin: greedy", "plugin: greeedy"));
  EXPECT_EQ(f.key, "setup_cover.plugin");
  EXPECT_NE(f.message.find("did you mean 'greedy'"), std::string::npos) << f.message;
  EXPECT_NE(f.message.find("exhaustive"), std::string::npos) << f.message;
}

TEST(Config, MissingMeshFileIsNamed) {
  auto f = runExpectingError(replace(kGood, "@DATA@/gmsh_lever.stl", "no/such/part.stl"));
  EXPECT_EQ(f.key, "scene.bodies[0].mesh");
  EXPECT_NE(f.message.find("file not found"), std::string::npos) << f.message;
  EXPECT_NE(f.message.find("no/such/part.stl"), std::string::npos) << f.message;
}

TEST(Config, RelativePathsResolveAgainstTheConfigFolder) {
  TempDir dir;
  std::filesystem::create_directories(dir.path() / "parts");
  std::filesystem::copy_file(dataDir() / "gmsh_lever.stl", dir.path() / "parts" / "lever.stl");
  std::filesystem::create_directories(dir.path() / "configs");
  const auto file = dir.write("configs/c.yaml", replace(kGood, "@DATA@/gmsh_lever.stl", "../parts/lever.stl"));
  app::RunOptions opt;
  opt.validateOnly = true;
  EXPECT_NO_THROW(app::runConfig(file, host(), NullProgress::instance(), opt));
}

TEST(Config, FeatureThatDoesNotExist) {
  auto f = runExpectingError(replace(kGood, "face: 3,", "face: 9999,"));
  EXPECT_EQ(f.key, "features[1].face");
  EXPECT_NE(f.message.find("does not exist"), std::string::npos) << f.message;
  EXPECT_EQ(f.line, 8);
}

TEST(Config, AKeepOutVolumeMustBeAPrimitive) {
  auto f = runExpectingError(replace(kGood, "role: workpiece}", "role: keep_out}"));
  EXPECT_EQ(f.key, "scene.bodies[0].role");
  EXPECT_EQ(f.line, 5);
  EXPECT_NE(f.message.find("box, sphere or cylinder"), std::string::npos) << f.message;
}

TEST(Config, DuplicateKeysAndNames) {
  auto a = runExpectingError(replace(kGood, "units: mm", "units: mm\nunits: in"));
  EXPECT_NE(a.message.find("duplicate key"), std::string::npos) << a.message;
  auto b = runExpectingError(replace(kGood, "name: f3", "name: p1"));
  EXPECT_NE(b.message.find("duplicate feature name"), std::string::npos) << b.message;
}

TEST(Config, YamlSyntaxErrorHasALine) {
  auto f = runExpectingError(replace(kGood, "cone:          {plugin: cubemap}", "cone: {plugin: cubemap"));
  EXPECT_NE(f.message.find("YAML syntax error"), std::string::npos) << f.message;
  EXPECT_GT(f.line, 0);
}

TEST(Config, FarMustExceedNear) {
  auto f = runExpectingError(replace(kGood, "near: 0, far: .inf", "near: 10, far: 5"));
  EXPECT_EQ(f.key, "probe.params.far");
  EXPECT_EQ(f.line, 9);
  EXPECT_EQ(f.exit, 3);
}

// A second YAML document would be ignored by a plain load, and a quoted number is a string in
// YAML: both are refused with the line, not taken silently.
TEST(Config, ASecondDocumentAndQuotedNumbersAreRefused) {
  auto doc = runExpectingError(std::string(kGood) + "---\ntask: calibration\n");
  EXPECT_NE(doc.message.find("a second YAML document"), std::string::npos) << doc.message;
  EXPECT_GT(doc.line, static_cast<int>(std::count(kGood, kGood + std::strlen(kGood), '\n')));  // at or after the '---'
  EXPECT_EQ(doc.exit, 3);
  auto number = runExpectingError(replace(kGood, "resolution: 16", "resolution: \"32\""));
  EXPECT_NE(number.message.find("got the quoted string \"32\""), std::string::npos) << number.message;
  EXPECT_EQ(number.key, "accessibility.params.resolution");
  auto real = runExpectingError(replace(kGood, "radius: 0", "radius: '1.5'"));
  EXPECT_NE(real.message.find("expected a number, got the quoted string \"1.5\""), std::string::npos) << real.message;
  auto flag = runExpectingError(replace(kGood, "images: false", "images: \"false\""));
  EXPECT_NE(flag.message.find("expected true or false"), std::string::npos) << flag.message;
}

TEST(Config, MissingSectionAndUnknownTask) {
  auto a = runExpectingError(replace(kGood, "accessibility: {plugin: discrete-gl, params: {resolution: 16, policy: center}}\n", ""));
  EXPECT_NE(a.message.find("missing required key 'accessibility'"), std::string::npos) << a.message;
  auto b = runExpectingError(replace(kGood, "task: inspection", "task: inspektion"));
  EXPECT_NE(b.message.find("did you mean 'inspection'"), std::string::npos) << b.message;
}

}  // namespace
