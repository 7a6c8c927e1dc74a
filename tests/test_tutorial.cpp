// The probe-plugin tutorial's example (docs/probe-plugin-tutorial.md), loaded as a user's plugin
// through a config's plugin_path, against the built-in straight probe: with no body it is the
// straight half-line probe, pixel for pixel; with a body it sees less, and only less.
#include <gtest/gtest.h>

#include "support/Run.h"
#include "support/TempConfig.h"

using namespace vantage;
using namespace vantage::test;

namespace {

json run(const TempDir& dir, const std::string& name, const std::string& probe) {
  const std::string text = std::string("task: inspection\nplugin_path: [") + VANTAGE_BINARY_DIR + "/tutorial-plugins]\n" +
                           "scene:\n  bodies:\n    - {name: part, mesh: @DATA@/nist_ctc01.stl, role: workpiece}\n"
                           "features:\n  - {name: top, face: 3, samples: 4}\n  - {name: lug-hole, face: 77, samples: 3}\n"
                           "  - {name: slot, face: 20, samples: 3}\n  - {name: above, points: [[10, 20, 160]]}\n"
                           "probe: " + probe + "\naccessibility: {plugin: discrete-gl, params: {resolution: 32}}\n"
                           "output: {images: false}\n";
  // The tutorial's folder is not a trusted one: the user says so, as --allow-config-plugins does.
  app::RunOptions opt;
  opt.outputOverride = dir.path() / name;
  opt.allowConfigPlugins = true;
  return readJson(app::runConfig(dir.write(name + ".yaml", text), host(), NullProgress::instance(), opt).report);
}

ConePtr cone(const json& j) {
  static auto rep = host().create<ConeRepresentation>("cone", "cubemap", params("cone", "cubemap"));
  return rep->deserialize(j);
}

TEST(Tutorial, SteppedProbeWithoutABodyIsTheStraightProbe) {
  TempDir dir;
  const json stepped = run(dir, "stepped", "{plugin: stepped-probe, params: {stylus_length: 30, body_radius: 0}}");
  const json straight = run(dir, "straight", "{plugin: straight}");
  EXPECT_EQ(stepped.at("plugins").at("probe").at("name"), "stepped-probe");
  ASSERT_EQ(stepped.at("features").size(), 4u);
  for (std::size_t f = 0; f < 4; ++f) {
    const auto a = cone(stepped["features"][f].at("gac")), b = cone(straight["features"][f].at("gac"));
    // (0, L) and (L, inf) blocked together are (0, inf) blocked: the same set, up to directions
    // whose hit lies at distance L itself.
    const double differ = a->intersect(*b->complement())->solidAngle() + b->intersect(*a->complement())->solidAngle();
    EXPECT_LT(differ, 0.001 * 4 * M_PI) << stepped["features"][f]["name"];
  }
}

TEST(Tutorial, SteppedProbeWithABodySeesLessAndOnlyLess) {
  TempDir dir;
  const json thick = run(dir, "thick", "{plugin: stepped-probe, params: {stylus_length: 10, body_radius: 12}}");
  const json thin = run(dir, "thin", "{plugin: stepped-probe, params: {stylus_length: 10, body_radius: 0}}");
  double lost = 0;
  for (std::size_t f = 0; f < 4; ++f) {
    const auto a = cone(thick["features"][f].at("gac")), b = cone(thin["features"][f].at("gac"));
    EXPECT_LT(a->intersect(*b->complement())->solidAngle(), 0.001 * 4 * M_PI) << "a thicker body freed directions";
    lost += b->solidAngle() - a->solidAngle();
  }
  EXPECT_GT(lost, 0.05) << "a 12 mm body behind a 10 mm stylus should block some directions in CTC-01's holes";
}

TEST(Tutorial, BadParametersAreConfigErrors) {
  TempDir dir;
  const auto config = dir.write("bad.yaml", std::string("task: inspection\nplugin_path: [") + VANTAGE_BINARY_DIR +
                                                "/tutorial-plugins]\nscene:\n  bodies:\n    - {name: part, box: {min: [0, 0, 0], max: [1, 1, 1]}}\n"
                                                "features:\n  - {name: p, points: [[0.5, 0.5, 2]]}\n"
                                                "probe: {plugin: stepped-probe, params: {stylus_length: 0}}\n"
                                                "accessibility: {plugin: discrete-gl}\n");
  const auto r = cli("validate " + config.string() + " --allow-config-plugins");
  EXPECT_EQ(r.exit, 3) << r.out;
  EXPECT_NE(r.out.find("probe.params.stylus_length"), std::string::npos) << r.out;
}

TEST(Tutorial, ItsFolderIsTrustedOnlyWhenTheUserSaysSo) {
  TempDir dir;
  const std::string folder = std::string(VANTAGE_BINARY_DIR) + "/tutorial-plugins";
  const auto config = dir.write("t.yaml", "task: inspection\nplugin_path: [" + folder +
                                              "]\nscene:\n  bodies:\n    - {name: part, box: {min: [0, 0, 0], max: [1, 1, 1]}}\n"
                                              "features:\n  - {name: p, points: [[0.5, 0.5, 2]]}\n"
                                              "probe: {plugin: stepped-probe, params: {stylus_length: 5}}\n"
                                              "accessibility: {plugin: discrete-gl}\n");
  const auto refused = cli("validate " + config.string());
  EXPECT_EQ(refused.exit, 3) << refused.out;
  EXPECT_NE(refused.out.find("t.yaml:2"), std::string::npos) << refused.out;
  EXPECT_NE(refused.out.find("not trusted"), std::string::npos) << refused.out;
  EXPECT_EQ(cli("validate " + config.string() + " --allow-config-plugins").exit, 0);
  EXPECT_EQ(cli("validate " + config.string() + " --plugin-path " + folder).exit, 0);
}

}  // namespace
