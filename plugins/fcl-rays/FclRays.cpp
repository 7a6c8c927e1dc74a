// `fcl-rays`: the direct visibility algorithm (DVA) of the 2005 paper, the baseline every other
// visibility backend is measured against. Each sight line is tested against each obstacle
// body with FCL.
//
// FCL 0.7 has no ray or segment primitive. A sight line becomes a capsule of tiny radius r
// whose axis is the segment: it collides with a triangle iff the segment passes within r of
// it, so it can only report "blocked" where an exact test would say "free" for lines grazing
// an obstacle within r — far below the width of a tracker's beam. (A degenerate one-triangle
// mesh would be exact in principle but relies on FCL's triangle–triangle test with a zero-area
// triangle, which is not specified to work.) Bodies are OBBRSS trees, which suit long, thin
// queries; each body's box rejects most lines before FCL is called.
#include <algorithm>
#include <memory>

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/narrowphase/collision.h>

#include "vantage/Error.h"
#include "vantage/PluginLibrary.h"
#include "vantage/Visibility.h"

namespace vantage::plugins {
namespace {

using Model = fcl::BVHModel<fcl::OBBRSSd>;

class FclRays final : public VisibilityBackend {
 public:
  explicit FclRays(const ParamValues& p)
      : radius_(p.getDouble("radius")), threads_(static_cast<int>(p.getInt("threads"))) {}

  VisibilityCapabilities capabilities() const override {
    return {.exact = false, .threadSafe = true, .parallel = threads_ != 1, .tolerance = 1e-6};
  }

  VisibilityMatrix compute(const VisibilityProblem& problem, const Termination& stop,
                           ProgressReporter& progress) override {
    const double size = visibility::sceneSize(problem);
    const double r = radius_ > 0 ? radius_ : 1e-8 * size;
    struct Entry {
      std::shared_ptr<Model> model;
      Box3 box;
    };
    std::vector<Entry> bodies;
    for (const Body* b : problem.obstacles.bodies) {
      if (b->mesh.triangles.empty()) continue;
      auto model = std::make_shared<Model>();
      std::vector<fcl::Vector3d> v(b->mesh.vertices.begin(), b->mesh.vertices.end());
      std::vector<fcl::Triangle> t;
      t.reserve(b->mesh.triangles.size());
      for (const auto& tri : b->mesh.triangles)
        t.emplace_back(static_cast<std::size_t>(tri[0]), static_cast<std::size_t>(tri[1]), static_cast<std::size_t>(tri[2]));
      model->beginModel(static_cast<int>(t.size()), static_cast<int>(v.size()));
      model->addSubModel(v, t);
      model->endModel();
      Box3 box = b->mesh.bounds();
      box.min().array() -= r;
      box.max().array() += r;
      bodies.push_back({std::move(model), box});
    }
    const fcl::Transform3d identity = fcl::Transform3d::Identity();
    return visibility::computeBySightLines(
        problem, threads_, 256, stop, progress,
        [&](std::size_t, std::span<const visibility::SightLine> lines, std::span<char> blocked) {
          for (std::size_t k = 0; k < lines.size(); ++k) {
            const Vec3 a = lines[k].from, b = lines[k].to;
            Box3 seg;
            seg.extend(a);
            seg.extend(b);
            const Vec3 axis = b - a;
            const double len = axis.norm();
            fcl::Capsuled capsule(r, len);
            fcl::Transform3d pose = fcl::Transform3d::Identity();
            pose.linear() = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), axis / len).toRotationMatrix();
            pose.translation() = 0.5 * (a + b);
            for (const auto& body : bodies) {
              if (!seg.intersects(body.box)) continue;
              fcl::CollisionRequestd request;
              fcl::CollisionResultd result;
              if (fcl::collide(&capsule, pose, body.model.get(), identity, request, result) > 0) {
                blocked[k] = 1;
                break;
              }
            }
          }
        });
  }

 private:
  double radius_;
  int threads_;
};

}  // namespace

VANTAGE_PLUGINS("fcl-rays",
    factoryOf<VisibilityBackend>(
        "fcl-rays", "1.0.0",
        "Direct visibility algorithm (the 2005 paper's DVA): every sight line tested against every "
        "obstacle body with FCL, as a capsule of tiny radius (OBBRSS trees).",
        {ParamSpec::real("radius", 0.0, 0.0, 1e6,
                         "capsule radius of a sight line (0: 1e-8 of the scene size); lines passing "
                         "closer than this to an obstacle count as blocked",
                         "length"),
         ParamSpec::integer("threads", 1, 0, 256, "worker threads (0: all cores; 1: the baseline)")},
        [](const ParamValues& p) { return new FclRays(p); }))

}  // namespace vantage::plugins
