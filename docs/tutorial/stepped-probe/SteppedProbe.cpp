// `stepped-probe`: the example plugin of docs/probe-plugin-tutorial.md. A touch-trigger probe as
// it is built: a ball on a thin stylus of length L, and behind it the probe body, a cylinder of
// radius R that reaches back to the ram. A direction is free for a point when the stylus segment
// (0, L) is free and the body, the segment (L, infinity) grown by R, is free too: the point's
// cone is the intersection of the two cones the backend computes.
#include <cmath>
#include <limits>

#include "vantage/Error.h"
#include "vantage/PluginLibrary.h"
#include "vantage/Probe.h"

namespace tutorial {
using namespace vantage;

class SteppedProbe final : public ProbeModel {
 public:
  explicit SteppedProbe(const ParamValues& p)
      : ball_(p.getDouble("ball_radius")), stylus_(p.getDouble("stylus_length")), body_(p.getDouble("body_radius")) {
    if (!(stylus_ > 0)) throw ParameterError("stylus_length", "the stylus must be longer than 0");
  }

  // The segment the job reports and checks the scene against: the whole probe, a half-line.
  Segment segment() const override { return Segment{0, std::numeric_limits<double>::infinity(), 0}; }

  std::vector<FeatureAccessibility> analyse(const ProbeContext& ctx, std::span<const Feature> features) override {
    const auto caps = ctx.backend.capabilities();
    if (!caps.truncated) throw PluginError("stepped-probe: backend '" + ctx.backend.pluginName() + "' cannot compute truncated cones");
    if (body_ > 0 && !caps.dilated)
      throw PluginError("stepped-probe: backend '" + ctx.backend.pluginName() + "' cannot compute dilated cones (body_radius > 0)");
    // Tip centres: the surface point moved out by the ball radius where the normal is known.
    std::vector<Vec3> points;
    std::vector<std::size_t> owner;
    for (std::size_t f = 0; f < features.size(); ++f)
      for (const auto& sp : features[f].points) {
        points.push_back(sp.position + ball_ * sp.normal);
        owner.push_back(f);
      }
    const auto stylus = pointConesInBatches(ctx, points, Segment{0, stylus_, 0}, 4096);
    const auto body = pointConesInBatches(ctx, points, Segment{stylus_, std::numeric_limits<double>::infinity(), body_}, 4096);
    std::vector<FeatureAccessibility> out(features.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      const ConePtr cone = stylus[i]->intersect(*body[i]);
      auto& fa = out[owner[i]];
      fa.points.push_back(points[i]);
      fa.pointCones.push_back(cone);
      fa.gac = fa.gac ? fa.gac->intersect(*cone) : cone;   // every point free
      fa.wgac = fa.wgac ? fa.wgac->unite(*cone) : cone;    // some point free
    }
    return out;
  }

  // For approach planning: the ball, the stylus and the body, tip centre at the origin, +z to the ram.
  std::vector<ProbePrimitive> geometry(const ProbeState&) const override {
    std::vector<ProbePrimitive> parts;
    if (ball_ > 0) parts.push_back({ProbePrimitive::Shape::Sphere, "ball", Vec3::Zero(), Vec3::Zero(), ball_});
    parts.push_back({ProbePrimitive::Shape::Capsule, "stylus", Vec3::Zero(), Vec3(0, 0, stylus_), 0.0});
    parts.push_back({ProbePrimitive::Shape::Capsule, "head", Vec3(0, 0, stylus_), Vec3(0, 0, 1e6), body_});
    return parts;
  }

  nlohmann::json describe() const override {
    return {{"ball_radius", ball_}, {"stylus_length", stylus_}, {"body_radius", body_}};
  }

 private:
  double ball_, stylus_, body_;
};

// The library and its one plugin: the name a config gives, a version, what it is, its parameters
// (with defaults, ranges and units) and how to make one.
VANTAGE_PLUGINS("stepped-probe",
    factoryOf<ProbeModel>(
        "stepped-probe", "1.0.0",
        "Tutorial example: a ball on a stylus of length L, and a probe body of radius R behind it.",
        {ParamSpec::real("ball_radius", 0.0, 0.0, 1e6, "tip-centre offset along the surface normal", "length"),
         ParamSpec::real("stylus_length", 20.0, 0.0, 1e6, "length L of the stylus, from the tip centre", "length"),
         ParamSpec::real("body_radius", 0.0, 0.0, 1e6, "radius R of the body behind the stylus", "length")},
        [](const ParamValues& p) { return new SteppedProbe(p); }))

}  // namespace tutorial
