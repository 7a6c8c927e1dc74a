// `bent` and `articulating-head`: probes whose tip segment (length d, direction v1) and ram
// (direction v2) differ. Both compute D1 and D2 with the configured backend (docs/design.md §1-2)
// and test the ram of a chosen setup with the orthographic depth map; they differ in which tip
// directions they may take: any direction of a lattice (bent), or the orientations of an indexed
// head relative to the ram (articulating-head).
#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <tuple>

#include <Eigen/Geometry>

#include "vantage/BentProbe.h"
#include "vantage/Error.h"
#include "vantage/Parallel.h"
#include "vantage/PluginLibrary.h"
#include "vantage/Visibility.h"

namespace vantage::plugins {
namespace {

// What both probes share: analysis, the depth map of the last setup asked about, D1'.
class BentBase : public ProbeModel {
 public:
  BentBase(bent::Geometry g, int threads) : g_(g), threads_(threads) {}
  /// The tip segment, of the stylus's largest radius (what validate checks the backend against).
  Segment segment() const override {
    double radius = 0.0;
    for (const Segment& s : bent::tipSections(g_)) radius = std::max(radius, s.radius);
    return Segment{0.0, g_.tipLength, radius};
  }
  bool bent() const override { return true; }
  double tipLength() const override { return g_.tipLength; }

  std::vector<FeatureAccessibility> analyse(const ProbeContext& ctx, std::span<const Feature> features) override {
    return bent::analyse(ctx, features, g_, pluginName());
  }

  std::vector<boost::dynamic_bitset<>> usableStates(const ProbeContext& ctx, std::span<const FeatureAccessibility> results,
                                                    const Vec3& v2, std::span<const ProbeState> states) override {
    return bent::usableStates(depthMap(ctx, v2), results, states, g_, ctx.stop);
  }

  // One depth map per setup, setups spread over `threads` threads.
  std::vector<std::vector<boost::dynamic_bitset<>>> usableStatesBatch(
      const ProbeContext& ctx, std::span<const FeatureAccessibility> results, std::span<const Vec3> setups,
      const std::vector<std::vector<ProbeState>>& states) override {
    if (states.size() != setups.size())
      throw PluginError(pluginName() + ": " + std::to_string(states.size()) + " state lists for " +
                        std::to_string(setups.size()) + " setups");
    std::vector<std::vector<boost::dynamic_bitset<>>> out(setups.size());
    const ObstacleSet obstacles = ObstacleSet::all(ctx.scene);
    parallelFor(setups.size(), threads_, ctx.stop, ctx.progress, [&](std::size_t s) {
      const RamDepthMap map(obstacles, setups[s], g_.depthResolution);
      out[s] = bent::usableStates(map, results, states[s], g_, ctx.stop);
    });
    return out;
  }

  ConePtr tipConeForSetup(const ProbeContext& ctx, const FeatureAccessibility& result, const Vec3& v2) override {
    int n = 64;
    if (result.tipCone) {
      const auto j = result.tipCone->serialize();
      if (j.contains("resolution")) n = j["resolution"].get<int>();
    }
    const bent::SegmentIndex exact(ObstacleSet::all(ctx.scene));
    return bent::primeCone(depthMap(ctx, v2), result, ctx.cones, g_, n, &exact);
  }

 protected:
  // The assembly in the probe frame: v1 along +z, the ram leaving the joint along v2.
  std::vector<ProbePrimitive> assembly(const ProbeState& s, double stylusRadius, double ballRadius) const {
    const Eigen::Quaterniond toFrame = Eigen::Quaterniond::FromTwoVectors(s.tipDirection.normalized(), Vec3::UnitZ());
    const Vec3 joint(0, 0, g_.tipLength);
    std::vector<ProbePrimitive> parts;
    if (ballRadius > 0) parts.push_back({ProbePrimitive::Shape::Sphere, "ball", Vec3::Zero(), Vec3::Zero(), ballRadius});
    parts.push_back({ProbePrimitive::Shape::Capsule, "stylus", Vec3::Zero(), joint, stylusRadius});
    parts.push_back({ProbePrimitive::Shape::Capsule, "ram", joint, joint + 1e6 * (toFrame * s.setupDirection.normalized()),
                     g_.ramRadius});
    return parts;
  }

  bent::Geometry g_;
  int threads_;

 private:
  const RamDepthMap& depthMap(const ProbeContext& ctx, const Vec3& v2) {
    const Vec3 dir = v2.normalized();
    if (!map_ || mapDirection_ != dir || mapScene_ != &ctx.scene) {
      map_.emplace(ObstacleSet::all(ctx.scene), dir, g_.depthResolution);
      mapDirection_ = dir;
      mapScene_ = &ctx.scene;
    }
    return *map_;
  }
  std::optional<RamDepthMap> map_;
  Vec3 mapDirection_ = Vec3::Zero();
  const Scene* mapScene_ = nullptr;
};

bent::Geometry common(const ParamValues& p, double tipLength, double offset, double ramRadius) {
  bent::Geometry g;
  g.tipLength = tipLength;
  g.offset = offset;
  g.ramRadius = ramRadius;
  g.samples = static_cast<std::size_t>(p.getInt("samples"));
  g.depthResolution = static_cast<int>(p.getInt("depth_resolution"));
  g.batch = static_cast<std::size_t>(p.getInt("batch"));
  return g;
}

class BentProbe final : public BentBase {
 public:
  explicit BentProbe(const ParamValues& p)
      : BentBase(common(p, p.getDouble("tip_length"), p.getDouble("ball_radius"), p.getDouble("ram_radius")),
                 static_cast<int>(p.getInt("threads"))),
        tipResolution_(static_cast<int>(p.getInt("tip_resolution"))), stylusRadius_(p.getDouble("stylus_radius")) {
    g_.stylusRadius = stylusRadius_;
    for (int face = 0; face < cubemap::kFaces; ++face)
      for (int r = 0; r < tipResolution_; ++r)
        for (int c = 0; c < tipResolution_; ++c) lattice_.push_back(cubemap::pixelCenter(face, r, c, tipResolution_));
  }

  std::vector<ProbeState> states(const Vec3& v2, std::span<const FeatureAccessibility> results) const override {
    std::vector<ProbeState> out;
    std::set<std::tuple<double, double, double>> seen;
    auto add = [&](const Vec3& v1) {
      if (!seen.emplace(v1.x(), v1.y(), v1.z()).second) return;
      ProbeState s;
      s.setupDirection = v2;
      s.tipDirection = v1;
      out.push_back(s);
    };
    for (const auto& v1 : lattice_) add(v1);
    for (const auto& r : results)
      for (const auto& v1 : r.tipSamples) add(v1);
    return out;
  }

  std::vector<ProbePrimitive> geometry(const ProbeState& s) const override {
    return assembly(s, stylusRadius_, g_.offset);
  }

  nlohmann::json describe() const override {
    return {{"tip_length", g_.tipLength},       {"ball_radius", g_.offset},
            {"ram_radius", g_.ramRadius},       {"stylus_radius", stylusRadius_},
            {"samples", g_.samples},            {"tip_resolution", tipResolution_},
            {"depth_resolution", g_.depthResolution}, {"threads", threads_}};
  }

 private:
  int tipResolution_;
  double stylusRadius_;
  std::vector<Vec3> lattice_;
};

class ArticulatingHead final : public BentBase {
 public:
  explicit ArticulatingHead(const ParamValues& p)
      : BentBase(common(p, p.getDouble("stylus_length") + p.getDouble("extension_length"), p.getDouble("ball_radius"),
                        p.getDouble("head_radius")),
                 static_cast<int>(p.getInt("threads"))),
        stylusLength_(p.getDouble("stylus_length")), extension_(p.getDouble("extension_length")),
        stylusRadius_(p.getDouble("stylus_radius")) {
    const auto& a = p.getList("a_range");
    const auto& b = p.getList("b_range");
    if (a.size() != 2 || !(a[1] >= a[0])) throw ParameterError("a_range", "a_range must be [min, max] with min <= max");
    if (b.size() != 2 || !(b[1] >= b[0])) throw ParameterError("b_range", "b_range must be [min, max] with min <= max");
    if (a[0] < 0 || a[1] > 180) throw ParameterError("a_range", "A angles must lie in [0, 180] degrees");
    if (b[1] - b[0] > 360 + 1e-9) throw ParameterError("b_range", "b_range may span at most 360 degrees");
    lattice_.aMin = a[0];
    lattice_.aMax = a[1];
    lattice_.bMin = b[0];
    lattice_.bMax = b[1];
    lattice_.step = p.getDouble("step_deg");
    angles_ = lattice_.angles();
    g_.stylusRadius = stylusRadius_;
    g_.stylusLength = stylusLength_;
    g_.extensionRadius = extensionRadius();
  }

  std::vector<ProbeState> states(const Vec3& v2, std::span<const FeatureAccessibility>) const override {
    std::vector<ProbeState> out;
    out.reserve(angles_.size());
    for (const auto& [a, b] : angles_) {
      ProbeState s;
      s.setupDirection = v2;
      s.tipDirection = bent::headTipDirection(v2, a, b);
      s.indexed = true;
      s.headA = a;
      s.headB = b;
      out.push_back(s);
    }
    return out;
  }

  std::vector<ProbePrimitive> geometry(const ProbeState& s) const override {
    auto parts = assembly(s, stylusRadius_, g_.offset);
    if (extension_ > 0) {
      // The stylus proper ends where the extension bar begins.
      parts[g_.offset > 0 ? 1 : 0].to = Vec3(0, 0, stylusLength_);
      parts.insert(parts.end() - 1, {ProbePrimitive::Shape::Capsule, "extension", Vec3(0, 0, stylusLength_),
                                     Vec3(0, 0, g_.tipLength), extensionRadius()});
    }
    parts.back().part = "head";
    return parts;
  }

  /// The extension bar, between the stem and the head: no thinner than the stem, and half the
  /// head's radius (a bar is narrower than the head it carries).
  double extensionRadius() const { return extension_ > 0 ? std::max(stylusRadius_, 0.5 * g_.ramRadius) : stylusRadius_; }

  nlohmann::json describe() const override {
    return {{"stylus_length", stylusLength_},
            {"extension_length", extension_},
            {"tip_length", g_.tipLength},
            {"ball_radius", g_.offset},
            {"stylus_radius", stylusRadius_},
            {"head_radius", g_.ramRadius},
            {"a_range", {lattice_.aMin, lattice_.aMax}},
            {"b_range", {lattice_.bMin, lattice_.bMax}},
            {"step_deg", lattice_.step},
            {"orientations", angles_.size()},
            {"samples", g_.samples},
            {"depth_resolution", g_.depthResolution},
            {"threads", threads_}};
  }

 private:
  double stylusLength_, extension_, stylusRadius_;
  bent::Lattice lattice_;
  std::vector<std::pair<double, double>> angles_;
};

std::vector<ParamSpec> sharedParams() {
  return {ParamSpec::integer("samples", 10, 1, 1 << 20,
                             "directions sampled from D1 whose joints give D2 (more: a larger, slower D2)"),
          ParamSpec::integer("depth_resolution", 1024, 16, 16384,
                             "cells across the orthographic depth map of the ram test (finer: less conservative)"),
          ParamSpec::integer("batch", 4096, 1, 1 << 20, "points per backend call"),
          ParamSpec::integer("threads", 1, 1, 256, "threads for the per-setup depth maps and state tests")};
}

}  // namespace

VANTAGE_PLUGINS("bent",
    factoryOf<ProbeModel>(
        "bent", "1.0.0",
        "Bent probe: a tip segment of length d along v1, then the ram along v2. D1 = GAC_(0,d), "
        "D2 from the joints of sampled D1 directions, D1' for a setup by the orthographic depth test.",
        [] {
          auto specs = std::vector<ParamSpec>{
              ParamSpec::real("tip_length", 20.0, 1e-9, 1e9, "d: tip centre to the joint", "length"),
              ParamSpec::real("ball_radius", 0.0, 0.0, 1e6,
                              "tip centre offset along the surface normal (stylus ball radius)", "length"),
              ParamSpec::real("ram_radius", 0.0, 0.0, 1e6, "radius of the ram, honoured by the depth test",
                              "length"),
              ParamSpec::real("stylus_radius", 0.0, 0.0, 1e6,
                              "stem radius: D1 is the cone of the stem of this radius (a dilated backend), and the "
                              "collision geometry of approach checks",
                              "length"),
              ParamSpec::integer("tip_resolution", 4, 1, 64,
                                 "tip directions the planner may choose: pixel centres of a cube map "
                                 "of this resolution, plus every feature's D1 samples")};
          for (auto& s : sharedParams()) specs.push_back(s);
          return specs;
        }(),
        [](const ParamValues& p) { return new BentProbe(p); }),
    factoryOf<ProbeModel>(
        "articulating-head", "1.0.0",
        "Indexed articulating head (PH10-like): stylus, ball and optional extension bar on a head "
        "whose A/B lattice sets the tip direction relative to the ram; plans pick lattice orientations.",
        [] {
          auto specs = std::vector<ParamSpec>{
              ParamSpec::real("stylus_length", 30.0, 1e-9, 1e9, "ball centre to the stylus mount", "length"),
              ParamSpec::real("extension_length", 0.0, 0.0, 1e9,
                              "extension bar between stylus and head (adds to the tip length)", "length"),
              ParamSpec::real("ball_radius", 1.0, 0.0, 1e6,
                              "stylus ball radius: the ball centre sits this far out along the normal", "length"),
              ParamSpec::real("stylus_radius", 0.5, 0.0, 1e6,
                              "stem radius: D1 is the cone of the stem (and extension bar) of this "
                              "radius, and the collision geometry of approach checks",
                              "length"),
              ParamSpec::real("head_radius", 0.0, 0.0, 1e6,
                              "radius of the head and ram, a dilated half-line from the joint", "length"),
              ParamSpec::list("a_range", {0.0, 105.0}, 0.0, 180.0,
                              "[min, max] A angle (tilt from the ram axis), degrees"),
              ParamSpec::list("b_range", {-180.0, 180.0}, -360.0, 360.0,
                              "[min, max] B angle (about the ram axis), degrees"),
              ParamSpec::real("step_deg", 7.5, 0.1, 180.0, "index step of both axes", "deg")};
          for (auto& s : sharedParams()) specs.push_back(s);
          return specs;
        }(),
        [](const ParamValues& p) { return new ArticulatingHead(p); }))

}  // namespace vantage::plugins
