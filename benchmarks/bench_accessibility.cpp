// Cones per point for the accessibility backends on real parts (Google Benchmark).
// Run: build/bin/bench_accessibility [--benchmark_filter=...]
// Each iteration computes the cones of a batch of surface points sampled from the part's faces;
// the reported time is per point (items_per_second is points per second).
#include <benchmark/benchmark.h>

#include <limits>
#include <map>
#include <span>

#include "vantage/Accessibility.h"
#include "vantage/Feature.h"
#include "vantage/MeshLoader.h"
#include "vantage/PluginHost.h"
#include "support/Subdivide.h"

using namespace vantage;
using vantage::test::subdivide;

namespace {

PluginHost& host() {
  static PluginHost h;
  static bool once = (h.discover(), true);
  (void)once;
  return h;
}

struct Part {
  Scene scene;
  std::vector<Vec3> points;
};

/// "file", "file#sN": the part, subdivided N times (x4 triangles each), or "file#open": the part
/// with its smallest triangle removed, so that it is no longer a solid (only its surface blocks:
/// the same cones but where a segment lies inside, without the solid test's cost).
const Part& part(const std::string& name) {
  const auto hash = name.find('#');
  const std::string file = name.substr(0, hash);
  const bool open = hash != std::string::npos && name.substr(hash) == "#open";
  const int times = hash == std::string::npos || open ? 0 : std::stoi(name.substr(hash + 2));
  static std::map<std::string, Part> cache;
  if (auto it = cache.find(name); it != cache.end()) return it->second;
  Part p;
  auto loader = host().create<MeshLoader>("mesh", "mesh-assimp", {});
  Body body;
  body.name = "part";
  body.role = BodyRole::Workpiece;
  body.mesh = loader->load(std::filesystem::path(VANTAGE_DATA_DIR) / file).mesh;
  for (int k = 0; k < times; ++k) body.mesh = subdivide(body.mesh);
  if (open) {
    std::size_t smallest = 0;
    for (std::size_t t = 0; t < body.mesh.triangleCount(); ++t)
      if (body.mesh.area(t) < body.mesh.area(smallest)) smallest = t;
    body.mesh.triangles.erase(body.mesh.triangles.begin() + static_cast<std::ptrdiff_t>(smallest));
    body.mesh.faceIds.erase(body.mesh.faceIds.begin() + static_cast<std::ptrdiff_t>(smallest));
  }
  p.scene.bodies.push_back(std::move(body));
  const auto& mesh = p.scene.bodies[0].mesh;
  // 64 points spread over the faces, deterministic.
  const int faces = mesh.faceCount();
  for (int i = 0; i < 64; ++i) {
    FaceSamplingOptions opt;
    opt.samples = 1;
    opt.seed = static_cast<std::uint64_t>(i);
    p.points.push_back(sampleFace(mesh, (i * 7919) % faces, opt).front().position);
  }
  return cache.emplace(name, std::move(p)).first->second;
}

void cones(benchmark::State& state, const std::string& backendName, const std::string& file, const std::string& policy,
           double far = std::numeric_limits<double>::infinity(), double near = 0.0, double radius = 0.0) {
  const int n = static_cast<int>(state.range(0));
  const Part& p = part(file);
  ParamValues params = ParamValues::defaults(host().factory("accessibility", backendName).parameters);
  const bool exact = backendName == "exact-cgal";
  if (!exact) params.set("resolution", std::int64_t{n});
  params.set("policy", policy);
  auto backend = host().create<AccessibilityBackend>("accessibility", backendName, params);
  auto rep = host().create<ConeRepresentation>("cone", exact ? "spherical-polygon" : "cubemap", {});
  backend->setObstacles(ObstacleSet::all(p.scene));
  // (exact-cgal takes a second or more a point: its first 8 points.)
  const std::span<const Vec3> points(p.points.data(), exact ? 8 : p.points.size());
  AccessibilityQuery q{points, Segment{near, far, radius}};
  if (!exact) backend->pointCones(q, *rep, Termination(), NullProgress::instance());  // warm-up: shader compilation
  for (auto _ : state) {
    auto result = backend->pointCones(q, *rep, Termination(), NullProgress::instance());
    benchmark::DoNotOptimize(result);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(points.size()));
  state.counters["us_per_point"] = benchmark::Counter(static_cast<double>(points.size()) * 1e-6,
                                                      benchmark::Counter::kIsIterationInvariantRate |
                                                          benchmark::Counter::kInvert);  // from real time (UseRealTime)
  state.counters["triangles"] = static_cast<double>(p.scene.triangleCount());
}

}  // namespace

// llvmpipe renders on its own threads: wall-clock time is the honest measure.
BENCHMARK_CAPTURE(cones, discrete_gl_ctc01_center, "discrete-gl", "nist_ctc01.stl", "center")
    ->Arg(32)->Arg(256)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(cones, discrete_gl_ctc01_pessimistic, "discrete-gl", "nist_ctc01.stl", "pessimistic")
    ->Arg(32)->Arg(256)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(cones, discrete_gl_ctc01_optimistic, "discrete-gl", "nist_ctc01.stl", "optimistic")
    ->Arg(32)->Arg(256)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(cones, discrete_gl_ftc10_center, "discrete-gl", "nist_ftc10.stl", "center")
    ->Arg(32)->Arg(256)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(cones, discrete_gl_ftc10_pessimistic, "discrete-gl", "nist_ftc10.stl", "pessimistic")
    ->Arg(32)->Arg(256)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(cones, discrete_gl_ftc10_optimistic, "discrete-gl", "nist_ftc10.stl", "optimistic")
    ->Arg(32)->Arg(256)->UseRealTime()->Unit(benchmark::kMillisecond);

// The speed issue's comparison: Embree rays against our rasterizer, on ~4k, ~18k and ~290k
// triangles (FTC-10 subdivided twice).
BENCHMARK_CAPTURE(cones, embree_ctc01_center, "embree", "nist_ctc01.stl", "center")
    ->Arg(32)->Arg(256)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(cones, raster_ctc01_center, "raster", "nist_ctc01.stl", "center")
    ->Arg(32)->Arg(256)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(cones, embree_ftc10_center, "embree", "nist_ftc10.stl", "center")
    ->Arg(32)->Arg(256)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(cones, raster_ftc10_center, "raster", "nist_ftc10.stl", "center")
    ->Arg(32)->Arg(256)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(cones, embree_ftc10x16_center, "embree", "nist_ftc10.stl#s2", "center")
    ->Arg(32)->Arg(256)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(cones, raster_ftc10x16_center, "raster", "nist_ftc10.stl#s2", "center")
    ->Arg(32)->Arg(256)->UseRealTime()->Unit(benchmark::kMillisecond);

// The cost of solidity (docs/design.md §2, Solids): a 20 mm segment (a bent probe's tip) on
// CTC-01 as a solid and with one triangle removed (a surface: no solid test runs).
BENCHMARK_CAPTURE(cones, raster_ctc01_tip20_solid, "raster", "nist_ctc01.stl", "center", 20.0)
    ->Arg(32)->Arg(128)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(cones, raster_ctc01_tip20_surface, "raster", "nist_ctc01.stl#open", "center", 20.0)
    ->Arg(32)->Arg(128)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(cones, raster_ctc01_tip20_pessimistic_solid, "raster", "nist_ctc01.stl", "pessimistic", 20.0)
    ->Arg(32)->Arg(128)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(cones, raster_ctc01_tip20_pessimistic_surface, "raster", "nist_ctc01.stl#open", "pessimistic", 20.0)
    ->Arg(32)->Arg(128)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(cones, embree_ctc01_tip20_solid, "embree", "nist_ctc01.stl", "center", 20.0)
    ->Arg(32)->Arg(128)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(cones, embree_ctc01_tip20_surface, "embree", "nist_ctc01.stl#open", "center", 20.0)
    ->Arg(32)->Arg(128)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(cones, discrete_gl_ctc01_tip20_solid, "discrete-gl", "nist_ctc01.stl", "center", 20.0)
    ->Arg(32)->Arg(128)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(cones, discrete_gl_ctc01_tip20_surface, "discrete-gl", "nist_ctc01.stl#open", "center", 20.0)
    ->Arg(32)->Arg(128)->UseRealTime()->Unit(benchmark::kMillisecond);

BENCHMARK_CAPTURE(cones, exact_ctc01_tip20_solid, "exact-cgal", "nist_ctc01.stl", "pessimistic", 20.0)
    ->Arg(0)->Iterations(1)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(cones, exact_ctc01_tip20_surface, "exact-cgal", "nist_ctc01.stl#open", "pessimistic", 20.0)
    ->Arg(0)->Iterations(1)->UseRealTime()->Unit(benchmark::kMillisecond);

// The cost of dilation: a shaft from 2 mm of radius 0 and 1 mm (docs/design.md §2, Probe volume).
#define VANTAGE_SHAFT(name, backend, policy, radius, arg)                                                           \
  BENCHMARK_CAPTURE(cones, name, backend, "nist_ctc01.stl", policy, std::numeric_limits<double>::infinity(), 2.0, radius) \
      ->Arg(arg)->UseRealTime()->Unit(benchmark::kMillisecond)
VANTAGE_SHAFT(raster_ctc01_shaft_r0, "raster", "center", 0.0, 64)->Arg(32)->Arg(128);
VANTAGE_SHAFT(raster_ctc01_shaft_r1, "raster", "center", 1.0, 64)->Arg(32)->Arg(128);
VANTAGE_SHAFT(raster_pessimistic_ctc01_shaft_r0, "raster", "pessimistic", 0.0, 64)->Arg(32)->Arg(128);
VANTAGE_SHAFT(raster_pessimistic_ctc01_shaft_r1, "raster", "pessimistic", 1.0, 64)->Arg(32)->Arg(128);
VANTAGE_SHAFT(embree_ctc01_shaft_r0, "embree", "center", 0.0, 64)->Arg(32)->Arg(128);
VANTAGE_SHAFT(embree_ctc01_shaft_r1, "embree", "center", 1.0, 64)->Arg(32)->Arg(128);
VANTAGE_SHAFT(exact_pessimistic_ctc01_shaft_r0, "exact-cgal", "pessimistic", 0.0, 0)->Iterations(1);
VANTAGE_SHAFT(exact_pessimistic_ctc01_shaft_r1, "exact-cgal", "pessimistic", 1.0, 0)->Iterations(1);
VANTAGE_SHAFT(exact_optimistic_ctc01_shaft_r0, "exact-cgal", "optimistic", 0.0, 0)->Iterations(1);
VANTAGE_SHAFT(exact_optimistic_ctc01_shaft_r1, "exact-cgal", "optimistic", 1.0, 0)->Iterations(1);
#undef VANTAGE_SHAFT

BENCHMARK_MAIN();
