// Plugins that load, run and return well-formed results that are wrong, as a plugin with a bug in
// its geometry or its proof would: the conformance kit must fail each, naming the test
// (tests/test_conformance_kit.cpp). A probe that sees through every body, a set-cover solver that
// takes every row and calls it optimal, a visibility backend that ignores the obstacles, a mesh
// loader that reads every file as the same inside-out cube, an approach verifier that verifies
// every goal by a straight line, an exporter that leaves a temporary beside its file, writes
// other bytes each time and lets a JSON exception out.
#include <filesystem>
#include <fstream>
#include <vector>

#include "vantage/Approach.h"
#include "vantage/Exporter.h"
#include "vantage/MeshLoader.h"
#include "vantage/PluginLibrary.h"
#include "vantage/Probe.h"
#include "vantage/SetCover.h"
#include "vantage/Visibility.h"

namespace {

using namespace vantage;

class SeeThroughProbe final : public ProbeModel {
 public:
  Segment segment() const override { return {}; }
  std::vector<FeatureAccessibility> analyse(const ProbeContext& ctx, std::span<const Feature> features) override {
    std::vector<FeatureAccessibility> out(features.size());
    for (std::size_t f = 0; f < features.size(); ++f) {
      out[f].gac = out[f].wgac = ctx.cones.full();
      for (const auto& p : features[f].points) {
        out[f].points.push_back(p.position);
        out[f].pointCones.push_back(ctx.cones.full());
      }
    }
    return out;
  }
  std::vector<ProbePrimitive> geometry(const ProbeState&) const override {
    return {{ProbePrimitive::Shape::Capsule, "stylus", Vec3::Zero(), Vec3(0, 0, 1e6), 0.0}};
  }
  nlohmann::json describe() const override { return nlohmann::json::object(); }
};

class EveryRowCover final : public SetCoverSolver {
 public:
  SetCoverCapabilities capabilities() const override { return {true, true, false}; }
  SetCoverResult solve(const SetCoverProblem& problem, const Termination&) override {
    SetCoverResult r;
    if (!setcover::uncoverable(problem).empty()) {
      r.status = SetCoverStatus::Infeasible;
      return r;
    }
    for (std::size_t k = 0; k < problem.rows.size(); ++k) r.chosen.push_back(k);
    r.cost = r.lowerBound = setcover::totalCost(problem, r.chosen);
    r.status = SetCoverStatus::Optimal;
    return r;
  }
};

class NoObstacles final : public VisibilityBackend {
 public:
  VisibilityCapabilities capabilities() const override { return {}; }
  VisibilityMatrix compute(const VisibilityProblem& problem, const Termination& stop, ProgressReporter&) override {
    visibility::validate(problem);
    if (stop()) throw InterruptedError("stopped");
    VisibilityMatrix m;
    m.targets = problem.targets.size();
    for (const auto& p : problem.positions) {
      boost::dynamic_bitset<> row(m.targets);
      for (std::size_t j = 0; j < m.targets; ++j) row[j] = visibility::admissible(problem, p, j);
      m.rows.push_back(row);
    }
    return m;
  }
};

class InsideOutCube final : public MeshLoader {
 public:
  std::vector<std::string> extensions() const override { return {"stl"}; }
  LoadedMesh load(const std::filesystem::path& file) const override {
    checkMeshFile(file, "a mesh file");
    LoadedMesh out;
    out.mesh = TriangleMesh::box(Vec3::Zero(), Vec3::Ones());
    for (auto& t : out.mesh.triangles) std::swap(t[1], t[2]);
    return out;
  }
};

class StraightLineApproach final : public ApproachVerifier {
 public:
  ApproachResult verify(const ApproachRequest& request, const Termination&) override {
    ApproachResult r;
    r.status = ApproachStatus::Verified;
    r.path = {request.point + 200 * request.normal, request.point};
    r.retract = {request.point, request.point + 5 * request.normal};
    r.length = 200 * request.normal.norm();
    r.planner = "direct";
    return r;
  }
  std::vector<ApproachObstacle> obstacles(const Scene& scene) override {
    std::vector<ApproachObstacle> out;
    for (const auto& b : scene.bodies) out.push_back({b.name, toString(b.role), "its triangles"});
    return out;
  }
};

class LeakyExporter final : public PlanExporter {
 public:
  std::vector<std::string> schemas() const override { return {"vantage.inspection/1"}; }
  std::vector<std::filesystem::path> write(const nlohmann::json& report, const std::filesystem::path& dir) const override {
    std::ofstream(dir / "plan.tmp") << "half";
    std::ofstream(dir / "plan.txt") << report.at("setups").size() << " setups, run " << ++runs_ << "\n";
    return {dir / "plan.txt"};
  }

 private:
  mutable int runs_ = 0;
};

const PluginManifest& manifest() {
  static const PluginManifest m{
      "wrong",
      {PluginFactory{"probe", "wrong-probe", ProbeModel::kInterfaceId, "0.1", "sees through every body", {},
                     [](const ParamValues&) -> Plugin* { return new SeeThroughProbe(); }},
       PluginFactory{"set-cover", "wrong-cover", SetCoverSolver::kInterfaceId, "0.1", "every row, called optimal", {},
                     [](const ParamValues&) -> Plugin* { return new EveryRowCover(); }},
       PluginFactory{"visibility", "wrong-visibility", VisibilityBackend::kInterfaceId, "0.1", "ignores the obstacles", {},
                     [](const ParamValues&) -> Plugin* { return new NoObstacles(); }},
       factoryOf<MeshLoader>("wrong-mesh", "0.1", "every file is the same inside-out cube", {},
                             [](const ParamValues&) { return new InsideOutCube(); }),
       factoryOf<ApproachVerifier>("wrong-approach", "0.1", "verifies every goal by a straight line", {},
                                   [](const ParamValues&) { return new StraightLineApproach(); }),
       factoryOf<PlanExporter>("wrong-export", "0.1", "leaves a temporary, other bytes each time", {},
                               [](const ParamValues&) { return new LeakyExporter(); })}};
  return m;
}

}  // namespace
VANTAGE_PLUGIN_LIBRARY(manifest)
