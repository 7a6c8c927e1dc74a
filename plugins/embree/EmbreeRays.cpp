// `embree-rays`: our fast visibility backend. All obstacle triangles go into one Embree BVH
// (robust, watertight triangle test); sight lines are cast as occlusion queries in packets of 16
// that share the target as origin, on every core. Coordinates are single precision, relative to
// the centre of the scene, so a sight line passing within about 1e-6 of the scene size of an
// obstacle edge may be decided differently from a double-precision test.
#include <algorithm>

#include "EmbreeScene.h"
#include "vantage/Visibility.h"

namespace vantage::plugins {
namespace {

class EmbreeRays final : public VisibilityBackend {
 public:
  explicit EmbreeRays(const ParamValues& p)
      : threads_(static_cast<int>(p.getInt("threads"))), packet_(p.getBool("packets")) {}

  VisibilityCapabilities capabilities() const override {
    return {.exact = false, .threadSafe = true, .parallel = threads_ != 1, .tolerance = 1e-5};
  }

  VisibilityMatrix compute(const VisibilityProblem& problem, const Termination& stop,
                           ProgressReporter& progress) override {
    const EmbreeScene es(problem.obstacles);
    return visibility::computeBySightLines(
        problem, threads_, 4096, stop, progress,
        [&](std::size_t, std::span<const visibility::SightLine> lines, std::span<char> blocked) {
          RTCIntersectContext context;
          rtcInitIntersectContext(&context);
          context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
          // One ray at a time is a packet with one valid lane.
          const std::size_t width = packet_ ? 16 : 1;
          for (std::size_t base = 0; base < lines.size(); base += width) {
            alignas(64) RTCRay16 rays{};
            alignas(64) int valid[16];
            const std::size_t count = std::min(width, lines.size() - base);
            for (std::size_t k = 0; k < 16; ++k) {
              valid[k] = k < count ? -1 : 0;
              if (k < count) es.setRay(rays, k, lines[base + k].from, lines[base + k].to - lines[base + k].from, 0.0f, 1.0f);
            }
            rtcOccluded16(valid, es.scene(), &context, &rays);
            for (std::size_t k = 0; k < count; ++k) blocked[base + k] = rays.tfar[k] < 0.0f;
          }
        });
  }

 private:
  int threads_;
  bool packet_;
};

}  // namespace

PluginFactory embreeRaysFactory() {
  return factoryOf<VisibilityBackend>(
      "embree-rays", "1.0.0",
      "Fast visibility: Embree BVH occlusion queries in packets of 16, on every core "
      "(single precision, robust triangle test).",
      {ParamSpec::integer("threads", 0, 0, 256, "worker threads (0: all cores)"),
       ParamSpec::boolean("packets", true, "cast rays 16 at a time (false: one at a time)")},
      [](const ParamValues& p) { return new EmbreeRays(p); });
}

}  // namespace vantage::plugins
