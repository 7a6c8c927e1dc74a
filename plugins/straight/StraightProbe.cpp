// `straight`: a straight probe, a half-line or a truncated segment (near, far) from the
// tip centre, optionally dilated by the shaft radius (the cone of X grown by r). A feature's
// GAC is the intersection of its points' cones, its WGAC their union (DESIGN.md §1).
#include <cmath>
#include <limits>

#include "vantage/Error.h"
#include "vantage/Probe.h"

namespace vantage::plugins {
namespace {

class StraightProbe final : public ProbeModel {
 public:
  explicit StraightProbe(const ParamValues& p)
      : near_(p.getDouble("near")), far_(p.getDouble("far")), radius_(p.getDouble("radius")),
        offset_(p.getDouble("offset")), batch_(static_cast<std::size_t>(p.getInt("batch"))) {
    if (!(far_ > near_))
      throw ParameterError("far", "far (" + std::to_string(far_) + ") must be greater than near (" + std::to_string(near_) + ")");
  }

  Segment segment() const override { return Segment{near_, far_, radius_}; }

  std::vector<FeatureAccessibility> analyse(const ProbeContext& ctx, std::span<const Feature> features) override {
    const auto caps = ctx.backend.capabilities();
    if ((near_ > 0 || std::isfinite(far_)) && !caps.truncated)
      throw PluginError("straight: backend '" + ctx.backend.pluginName() + "' cannot compute truncated cones (near/far)");
    if (radius_ > 0 && !caps.dilated)
      throw PluginError("straight: backend '" + ctx.backend.pluginName() + "' cannot compute dilated cones (radius > 0)");

    std::vector<Vec3> points;
    std::vector<std::size_t> owner;
    for (std::size_t f = 0; f < features.size(); ++f) {
      if (features[f].points.empty()) throw InputError("", "feature '" + features[f].name + "' has no points");
      for (const auto& sp : features[f].points) {
        points.push_back(sp.position + offset_ * sp.normal);
        owner.push_back(f);
      }
    }
    const std::vector<ConePtr> cones = pointConesInBatches(ctx, points, segment(), batch_);
    std::vector<FeatureAccessibility> out(features.size());
    for (std::size_t i = 0; i < cones.size(); ++i) {
      auto& fa = out[owner[i]];
      fa.points.push_back(points[i]);
      fa.gac = fa.gac ? fa.gac->intersect(*cones[i]) : cones[i];
      fa.wgac = fa.wgac ? fa.wgac->unite(*cones[i]) : cones[i];
      fa.pointCones.push_back(cones[i]);
    }
    return out;
  }

  std::vector<ProbePrimitive> geometry(const ProbeState&) const override {
    std::vector<ProbePrimitive> parts;
    if (offset_ > 0) parts.push_back({ProbePrimitive::Shape::Sphere, "ball", Vec3::Zero(), Vec3::Zero(), offset_});
    const double length = std::isfinite(far_) ? far_ : 1e6;
    parts.push_back({ProbePrimitive::Shape::Capsule, "stylus", Vec3(0, 0, near_), Vec3(0, 0, length), radius_});
    return parts;
  }

  nlohmann::json describe() const override {
    return {{"near", near_}, {"far", std::isfinite(far_) ? nlohmann::json(far_) : nlohmann::json(".inf")},
            {"radius", radius_}, {"offset", offset_}};
  }

 private:
  double near_, far_, radius_, offset_;
  std::size_t batch_;
};

const PluginManifest& manifest() {
  static const PluginManifest m{
      "straight",
      {PluginFactory{"probe", "straight", ProbeModel::kInterfaceId, "1.0.0",
                     "Straight probe: half-line, truncated segment (near, far) and dilated (shaft radius) "
                     "accessibility; GAC and WGAC of each feature.",
                     {ParamSpec::real("near", 0.0, 0.0, 1e12, "start of the probe segment along the direction", "length"),
                      ParamSpec::real("far", std::numeric_limits<double>::infinity(), 0.0, 1e12,
                                      "end of the probe segment (.inf: a half-line)", "length", true),
                      ParamSpec::real("radius", 0.0, 0.0, 1e6, "shaft radius: the cone is that of the obstacles grown by it", "length"),
                      ParamSpec::real("offset", 0.0, 0.0, 1e6,
                                      "tip-centre offset along the surface normal (the stylus ball radius) for "
                                      "points with a known normal",
                                      "length"),
                      ParamSpec::integer("batch", 4096, 1, 1 << 20, "points per backend call")},
                     [](const ParamValues& p) -> Plugin* { return new StraightProbe(p); }}}};
  return m;
}

}  // namespace
}  // namespace vantage::plugins

VANTAGE_PLUGIN_LIBRARY(vantage::plugins::manifest)
