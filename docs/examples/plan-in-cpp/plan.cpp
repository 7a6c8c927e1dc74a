// Plans an inspection from C++: a plate with a wall on it, three features, the straight probe and
// the raster backend, all chosen in code; prints the setups and the PIPs. docs/planning.md walks
// through it.
#include <cstdio>
#include <memory>

#include "vantage/PluginHost.h"
#include "vantage/Primitives.h"
#include "vantage/planning/Inspection.h"

using namespace vantage;

namespace {

Feature point(const std::string& name, const Vec3& p, const Vec3& normal) {
  Feature f;
  f.name = name;
  f.points.push_back({p, normal, -1});
  return f;
}

// A plugin with its default parameters, some set here.
template <class Interface>
std::shared_ptr<Interface> make(PluginHost& host, const std::string& kind, const std::string& name,
                                std::initializer_list<std::pair<const char*, ParamValue>> values = {}) {
  ParamValues p = ParamValues::defaults(host.factory(kind, name).parameters);
  for (const auto& [k, v] : values) p.set(k, v);
  return host.create<Interface>(kind, name, p);
}

}  // namespace

int main() try {
  PluginHost host;
  host.addSearchPath(PLUGIN_DIR);
  host.discover();

  planning::InspectionProblem problem;
  auto scene = std::make_shared<Scene>();
  scene->bodies.push_back(boxBody("plate", BodyRole::Workpiece, Vec3(-50, -50, -10), Vec3(50, 50, 0)));
  scene->bodies.push_back(boxBody("wall", BodyRole::Fixture, Vec3(10, -50, 0), Vec3(12, 50, 20)));
  problem.scene = scene;
  problem.features = {point("top", Vec3(0, 0, 0.5), Vec3::UnitZ()), point("under", Vec3(0, 0, -10.5), -Vec3::UnitZ()),
                      point("by_the_wall", Vec3(9.5, 0, 0.5), Vec3::UnitZ())};
  problem.probe = make<ProbeModel>(host, "probe", "straight", {{"far", 60.0}});
  problem.backend = make<AccessibilityBackend>(host, "accessibility", "raster", {{"resolution", std::int64_t{64}}});
  problem.cones = make<ConeRepresentation>(host, "cone", "cubemap");
  problem.solver = make<SetCoverSolver>(host, "set-cover", "exact");
  problem.setups.from = planning::SetupSource::List;  // the fixture's orientations (default: stable poses)
  problem.setups.directions = {Vec3::UnitZ(), -Vec3::UnitZ(), Vec3::UnitX(), -Vec3::UnitX()};

  const planning::InspectionPlan plan = planning::planInspection(problem);
  std::printf("%zu of %zu features accessible, %zu setup(s), %s\n", plan.accessibleCount(), problem.features.size(),
              plan.plan.cover.size, plan.plan.cover.optimal ? "optimal" : "not proven optimal");
  for (std::size_t s = 0; s < plan.plan.setups.size(); ++s) {
    const planning::Setup& setup = plan.plan.setups[s];
    const Vec3 d = setup.direction + Vec3::Zero();  // (no "-0")
    std::printf("setup %zu: direction (%g, %g, %g):", s, d.x() + 0.0, d.y() + 0.0, d.z() + 0.0);
    for (auto f : setup.features)
      std::printf(" %s (clearance %.2f mm)", problem.features[f].name.c_str(), plan.margins.at(f).clearanceMm);
    std::printf("\n");
  }
  return plan.status == planning::PlanStatus::Complete ? 0 : 130;
} catch (const vantage::Error& e) {
  std::fprintf(stderr, "plan-in-cpp: %s\n", e.what());
  return e.exitCode();
}
