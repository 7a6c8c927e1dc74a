// `straight`: a straight probe, a half-line or a truncated segment (near, far) from the
// tip centre, optionally dilated by the shaft radius (the cone of X grown by r). A feature's
// GAC is the intersection of its points' cones, its WGAC their union (docs/design.md §1). With a
// backend that computes cones of whole faces (capabilities().faces), a face feature's GAC is
// that of the whole face instead (every point of its relative interior, docs/design.md §2 sweeps),
// unless `face_cones: points`; the report says which (`gac_from`). Under `pessimistic` sampling a
// planar face's GAC from points holds for the sampled points (the ones a program probes), or,
// with `face_bound: sound`, for every point of the face (vantage/FaceBound.h): the report's
// `gac_sound`, `sampling_radius` and `bound_points`.
#include <algorithm>
#include <cmath>
#include <limits>

#include "vantage/Error.h"
#include "vantage/FaceBound.h"
#include "vantage/PluginLibrary.h"
#include "vantage/Probe.h"

namespace vantage::plugins {
namespace {

class StraightProbe final : public ProbeModel {
 public:
  explicit StraightProbe(const ParamValues& p)
      : near_(p.getDouble("near")), far_(p.getDouble("far")), radius_(p.getDouble("radius")),
        offset_(p.getDouble("offset")), batch_(static_cast<std::size_t>(p.getInt("batch"))),
        wholeFaces_(p.getString("face_cones") == "auto"), soundFaces_(p.getString("face_bound") == "sound"),
        boundSpacing_(p.getDouble("bound_spacing")) {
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
    wholeFaceCones(ctx, features, out);
    if (ctx.backend.policy() == SamplingPolicy::Pessimistic) soundFaceCones(ctx, features, out);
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
  // Replaces the GAC of each face feature by the backend's cone of the whole face (tip-centre
  // region: the face's triangles moved by the offset along its normal) where it can.
  void wholeFaceCones(const ProbeContext& ctx, std::span<const Feature> features, std::vector<FeatureAccessibility>& out) const {
    std::vector<FaceRegion> regions;
    std::vector<std::size_t> owner;
    for (std::size_t f = 0; f < features.size(); ++f) {
      auto& extra = out[f].extra;
      extra["gac_from"] = "points";
      if (features[f].face < 0) continue;
      if (!wholeFaces_ || !ctx.backend.capabilities().faces) continue;
      if (near_ > 0 || std::isfinite(far_) || radius_ > 0) {
        extra["gac_note"] = "whole-face cones are computed for half-line probes only";
        continue;
      }
      FaceRegion region;
      std::string why;
      if (!tipCentreRegion(ctx.scene, features[f], offset_, region, why)) {
        extra["gac_note"] = why;
        continue;
      }
      regions.push_back(std::move(region));
      owner.push_back(f);
    }
    if (regions.empty()) return;
    // All faces in one call: the backend may spread them over threads.
    const auto cones = ctx.backend.faceCones(FaceQuery{regions, segment()}, ctx.cones, ctx.stop, ctx.progress);
    if (cones.size() != regions.size())
      throw PluginError("backend '" + ctx.backend.pluginName() + "' returned " + std::to_string(cones.size()) +
                        " face cones for " + std::to_string(regions.size()) + " faces");
    for (std::size_t i = 0; i < regions.size(); ++i) {
      if (!cones[i]) throw PluginError("backend '" + ctx.backend.pluginName() + "' returned no cone for face '" + regions[i].name + "'");
      out[owner[i]].gac = cones[i];
      out[owner[i]].extra["gac_from"] = "face";
    }
  }

  // Pessimistic sampling: the GAC of a planar face from its points becomes one that lies inside
  // the cone of every point of the face (FaceBound.h): the cones of points covering the face
  // within h, for the shaft radius grown by h, against the obstacles cut to the half-space above
  // the plane at height offset - radius over the face (where the swept probe lies), and the
  // directions that leave the face, intersected with the points' own cones. The backend's
  // obstacles are put back afterwards.
  void soundFaceCones(const ProbeContext& ctx, std::span<const Feature> features, std::vector<FeatureAccessibility>& out) const {
    const auto caps = ctx.backend.capabilities();
    bool changed = false;
    const ObstacleSet all = ObstacleSet::all(ctx.scene);
    const Box3 box = all.bounds();
    const double diagonal = box.isEmpty() ? 1.0 : box.diagonal().norm();
    const double tau = 1e-6 * diagonal;
    for (std::size_t f = 0; f < features.size(); ++f) {
      auto& fa = out[f];
      auto& extra = fa.extra;
      if (features[f].face < 0 || extra.value("gac_from", "") != "points" || !fa.gac) continue;
      extra["gac_sound"] = false;
      if (!soundFaces_) continue;
      if (!caps.dilated) {
        extra["gac_note"] = "backend '" + ctx.backend.pluginName() + "' has no dilated cones: the GAC holds for the sampled points only";
        continue;
      }
      FaceRegion region;
      std::string why;
      Vec3 normal;
      if (!tipCentreRegion(ctx.scene, features[f], offset_, region, why, &normal)) {
        extra["gac_note"] = why + "; the GAC holds for the sampled points only";
        continue;
      }
      if (normal.isZero()) {
        extra["gac_note"] = "curved face: the GAC holds for the sampled points only";
        continue;
      }
      // Points that cover the tip-centre region within h (their own grid, not the feature's
      // probing points), each standing for the points within h of it.
      const double spacing = boundSpacing_ > 0 ? boundSpacing_ : 0.02 * diagonal;
      const facebound::Covering grid = facebound::cover(region.triangles, spacing);
      const double h = grid.radius;
      extra["sampling_radius"] = h;
      extra["bound_points"] = grid.points.size();
      // The tip-centre plane is at height offset over the face; the probe's tube reaches its
      // radius below it, the tube around a covering point h further. Geometry within tau above
      // offset - radius is left out, as the backends ignore what lies within epsilon of a tip
      // point (the face itself when the radius equals the offset).
      const Vec3 origin = region.triangles[0][0] - (radius_ - tau) * normal;
      const std::vector<Body> above = facebound::clipAbove(all, origin, normal);
      ConePtr sound = fa.gac;
      if (!above.empty()) {
        ObstacleSet cut;
        for (const Body& b : above) cut.bodies.push_back(&b);
        ctx.backend.setObstacles(cut);
        changed = true;
        const auto cones = pointConesInBatches(ctx, grid.points, Segment{near_, far_, radius_ + h}, batch_);
        for (const auto& c : cones) sound = sound->intersect(*c);
      }
      const int n = sound->serialize().value("resolution", 0);
      if (n > 0) sound = sound->intersect(*ctx.cones.fromCubeBitmap(facebound::openHemisphere(normal, n)));
      fa.gac = sound;
      extra["gac_sound"] = true;
    }
    if (changed) ctx.backend.setObstacles(all);
  }

  double near_, far_, radius_, offset_;
  std::size_t batch_;
  bool wholeFaces_;
  bool soundFaces_;
  double boundSpacing_;
};

}  // namespace

VANTAGE_PLUGINS("straight",
    factoryOf<ProbeModel>(
        "straight", "1.0.0",
        "Straight probe: half-line, truncated segment (near, far) and dilated (shaft radius) "
        "accessibility; GAC and WGAC of each feature.",
        {ParamSpec::real("near", 0.0, 0.0, 1e12, "start of the probe segment along the direction", "length"),
         ParamSpec::real("far", std::numeric_limits<double>::infinity(), 0.0, 1e12,
                         "end of the probe segment (.inf: a half-line)", "length", true),
         ParamSpec::real("radius", 0.0, 0.0, 1e6, "shaft radius: the cone is that of the obstacles grown by it",
                         "length"),
         ParamSpec::real("offset", 0.0, 0.0, 1e6,
                         "tip-centre offset along the surface normal (the stylus ball radius) for "
                         "points with a known normal",
                         "length"),
         ParamSpec::integer("batch", 4096, 1, 1 << 20, "points per backend call"),
         ParamSpec::choice("face_cones", "auto", {"auto", "points"},
                           "a face feature's GAC: auto (the cone of the whole face where the backend "
                           "computes one, else its points' cones intersected) or points (always the "
                           "points')"),
         ParamSpec::choice("face_bound", "samples", {"samples", "sound"},
                           "pessimistic sampling, a planar face's GAC from points: samples (inside the "
                           "cones of the sampled points, the ones a program probes) or sound (inside the "
                           "cone of every point of the face: the cones of points covering it, grown by "
                           "their covering radius)"),
         ParamSpec::real("bound_spacing", 0.0, 0.0, 1e9,
                         "face_bound sound: the spacing of the points that cover the face (0: 2 % of "
                         "the scene's bounding-box diagonal)",
                         "length")},
        [](const ParamValues& p) { return new StraightProbe(p); }))

}  // namespace vantage::plugins
