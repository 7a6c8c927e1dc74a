// `embree`: accessibility cones by ray casting with Embree, the reference a user would otherwise
// write. For each query point and each cube-map pixel, the pixel-centre ray is cast over the
// segment (max(near, ε), far) as an occlusion query, 16 rays of a pixel row per packet, points
// spread over all cores. Centre sampling only: rays cannot prove a whole pixel free or blocked.
// A ray has no radius: for dilated segments the pixel-centre segment's distance to the triangles
// near it decides (dilation::blockNear, over a tree of the triangles made on first use).
#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>

#include "EmbreeScene.h"
#include "vantage/Accessibility.h"
#include "vantage/Dilation.h"
#include "vantage/Parallel.h"
#include "vantage/Solid.h"
#include "vantage/Visibility.h"

namespace vantage::plugins {
namespace {

class EmbreeCones final : public AccessibilityBackend {
 public:
  explicit EmbreeCones(const ParamValues& p)
      : n_(static_cast<int>(p.getInt("resolution"))), epsilon_(p.getDouble("epsilon")),
        threads_(static_cast<int>(p.getInt("threads"))) {
    if (p.getString("policy") != "center")
      throw ParameterError("policy", "embree casts pixel-centre rays: only policy 'center' is possible");
  }

  AccessibilityCapabilities capabilities() const override {
    return {.exact = false, .policies = {SamplingPolicy::Center}, .truncated = true, .dilated = true,
            .threadSafe = true, .batched = true, .coneRepresentation = "cubemap", .resolution = n_};
  }
  SamplingPolicy policy() const override { return SamplingPolicy::Center; }

  void setObstacles(const ObstacleSet& obstacles) override {
    std::lock_guard lock(mutex_);
    scene_ = std::make_shared<const EmbreeScene>(obstacles);
    solids_ = std::make_shared<const solid::SolidIndex>(obstacles);
    // The triangles are kept (the obstacle set need not outlive this call); their tree is made
    // only when a dilated segment needs it.
    triangles_.clear();
    closed_.clear();
    for (std::size_t b = 0; b < obstacles.bodies.size(); ++b) {
      closed_.push_back(solids_->holds(obstacles.bodies[b]));
      const TriangleMesh& m = obstacles.bodies[b]->mesh;
      for (std::size_t t = 0; t < m.triangles.size(); ++t)
        if (m.areaNormal(t).squaredNorm() > 0)
          triangles_.push_back({m.vertex(t, 0), m.vertex(t, 1), m.vertex(t, 2), static_cast<std::uint32_t>(b)});
    }
    tree_.reset();
    const Box3 b = obstacles.bounds();
    diagonal_ = b.isEmpty() ? 1.0 : b.diagonal().norm();
  }

  std::vector<ConePtr> pointCones(const AccessibilityQuery& query, const ConeRepresentation& cones,
                                  const Termination& stop, ProgressReporter& progress) override {
    std::shared_ptr<const EmbreeScene> scene;
    std::shared_ptr<const solid::SolidIndex> solids;
    std::shared_ptr<const dilation::ObstacleIndex> tree;
    {
      std::lock_guard lock(mutex_);
      if (query.segment.radius > 0 && scene_ && !tree_) tree_ = std::make_shared<const dilation::ObstacleIndex>(triangles_, closed_, threads_);
      scene = scene_;
      solids = solids_;
      tree = tree_;
    }
    if (!scene) throw PluginError("embree: pointCones called before setObstacles");
    const Segment& seg = query.segment;
    checkQuery("embree", query);
    const int n = n_;
    // Unit directions of every pixel centre, once.
    std::vector<Vec3> dirs(static_cast<std::size_t>(6) * n * n);
    for (int f = 0; f < 6; ++f)
      for (int r = 0; r < n; ++r)
        for (int c = 0; c < n; ++c) dirs[cubemap::bitIndex(f, r, c, n)] = cubemap::pixelCenter(f, r, c, n).normalized();
    const float t0 = static_cast<float>(std::max(seg.near, epsilon_ * diagonal_));
    const float t1 = std::isinf(seg.far) ? std::numeric_limits<float>::infinity() : static_cast<float>(seg.far);
    std::vector<CubeBitmap> bits(query.points.size());
    progress.begin("cones (embree)", query.points.size());
    parallelFor(query.points.size(), threads_, stop, progress, [&](std::size_t i) {
      CubeBitmap free(n, false);
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
      for (std::size_t base = 0; base < dirs.size(); base += 16) {
        alignas(64) RTCRay16 rays{};
        alignas(64) int valid[16];
        const std::size_t count = std::min<std::size_t>(16, dirs.size() - base);
        for (std::size_t k = 0; k < 16; ++k) {
          valid[k] = k < count ? -1 : 0;
          if (k < count) scene->setRay(rays, k, query.points[i], dirs[base + k], t0, t1);
        }
        rtcOccluded16(valid, scene->scene(), &context, &rays);
        for (std::size_t k = 0; k < count; ++k)
          if (rays.tfar[k] >= 0.0f) free.set(base + k);
      }
      // Segments wholly inside a solid (docs/design.md §2).
      solid::blockInside(free, query.points[i], t0, seg.far, *solids);
      if (seg.radius > 0) dilation::blockNear(free, query.points[i], t0, seg.far, seg.radius, SamplingPolicy::Center, *tree);
      bits[i] = std::move(free);
    });
    progress.end();
    std::vector<ConePtr> out;
    out.reserve(bits.size());
    for (auto& b : bits) out.push_back(cones.fromCubeBitmap(std::move(b)));
    return out;
  }

 private:
  int n_;
  double epsilon_;
  int threads_;
  double diagonal_ = 1.0;
  std::mutex mutex_;
  std::shared_ptr<const EmbreeScene> scene_;
  std::shared_ptr<const solid::SolidIndex> solids_;
  std::vector<TriangleTree::Triangle> triangles_;  ///< the obstacles', for the tree below
  std::vector<bool> closed_;  ///< per body: a solid (solid::SolidIndex holds it)
  std::shared_ptr<const dilation::ObstacleIndex> tree_;  ///< for dilated segments, made on first use
};

}  // namespace

PluginFactory embreeConesFactory() {
  return factoryOf<AccessibilityBackend>(
      "embree", "1.0.0",
      "Cones by casting every pixel-centre ray with Embree (packets of 16, all cores); centre sampling, "
      "truncated and dilated segments.",
      {ParamSpec::integer("resolution", 32, 8, 1024, "pixels per cube-face edge (N of the 6 x N x N map)"),
       ParamSpec::choice("policy", "center", {"center"}, "sampling policy (rays give centre sampling only)"),
       ParamSpec::real("epsilon", 1e-6, 1e-12, 1e-2,
                       "rays start at epsilon x (scene bounding-box diagonal) from the point: the paper's shrink of a "
                       "face into its relative interior"),
       ParamSpec::integer("threads", 0, 0, 256, "worker threads over points (0: all cores)")},
      [](const ParamValues& p) { return new EmbreeCones(p); });
}

}  // namespace vantage::plugins
