// Plugins that load fine and then misbehave at run time, as a buggy third-party plugin would:
// each has a `fault` parameter choosing how. The host's guards (vantage/Guard.h) must turn
// every fault into a PluginError naming the plugin.
#include <cmath>
#include <stdexcept>
#include <vector>

#include "vantage/Accessibility.h"
#include "vantage/Cone.h"
#include "vantage/PluginLibrary.h"
#include "vantage/Probe.h"
#include "vantage/SetCover.h"
#include "vantage/Visibility.h"

namespace {

using namespace vantage;

/// A cone whose solid angle is NaN, as garbage arithmetic in a plugin would produce.
class NanCone final : public DirectionCone {
 public:
  explicit NanCone(ConePtr like) : like_(std::move(like)) {}
  std::string representation() const override { return like_->representation(); }
  bool contains(const Vec3& d) const override { return like_->contains(d); }
  double solidAngle() const override { return std::nan(""); }
  bool isEmpty() const override { return false; }
  bool isFull() const override { return false; }
  ConePtr complement() const override { return like_->complement(); }
  ConePtr intersect(const DirectionCone& o) const override { return like_->intersect(o); }
  ConePtr unite(const DirectionCone& o) const override { return like_->unite(o); }
  bool isSubsetOf(const DirectionCone& o) const override { return like_->isSubsetOf(o); }
  std::vector<Vec3> sample(std::size_t count, std::uint64_t) const override {
    return std::vector<Vec3>(count, Vec3::Constant(std::nan("")));
  }
  nlohmann::json serialize() const override { return like_->serialize(); }
  CubeBitmap rasterize(int resolution) const override { return like_->rasterize(resolution); }

 private:
  ConePtr like_;
};

class FaultyCones final : public AccessibilityBackend {
 public:
  explicit FaultyCones(const ParamValues& p) : fault_(p.getString("fault")) {}
  AccessibilityCapabilities capabilities() const override {
    AccessibilityCapabilities c;
    c.policies = {SamplingPolicy::Center};
    return c;
  }
  SamplingPolicy policy() const override { return SamplingPolicy::Center; }
  void setObstacles(const ObstacleSet&) override {
    if (fault_ == "throw-on-obstacles") throw std::out_of_range("vector::_M_range_check: __n (which is 7) >= this->size() (which is 3)");
  }
  std::vector<ConePtr> pointCones(const AccessibilityQuery& q, const ConeRepresentation& cones, const Termination&,
                                  ProgressReporter&) override {
    if (fault_ == "throw") throw std::runtime_error("segment tree corrupted");
    if (fault_ == "throw-int") throw 42;
    std::vector<ConePtr> out(q.points.size(), cones.full());
    if (fault_ == "wrong-count") out.pop_back();
    if (fault_ == "null" && !out.empty()) out.back() = nullptr;
    if (fault_ == "nan" && !out.empty()) out.front() = std::make_shared<NanCone>(cones.full());
    return out;
  }

 private:
  std::string fault_;
};

class FaultyCover final : public SetCoverSolver {
 public:
  explicit FaultyCover(const ParamValues& p) : fault_(p.getString("fault")) {}
  SetCoverCapabilities capabilities() const override { return {}; }
  SetCoverResult solve(const SetCoverProblem& problem, const Termination&) override {
    if (fault_ == "throw") throw std::logic_error("matrix not positive definite");
    SetCoverResult r;
    r.status = SetCoverStatus::Feasible;
    if (fault_ == "out-of-range") r.chosen = {problem.rows.size() + 3};
    if (fault_ == "uncovered") r.chosen = {};  // covers nothing, yet claims to be a cover
    if (fault_ == "nan-cost") r.cost = std::nan("");
    return r;
  }

 private:
  std::string fault_;
};

class FaultyVisibility final : public VisibilityBackend {
 public:
  explicit FaultyVisibility(const ParamValues& p) : fault_(p.getString("fault")) {}
  VisibilityCapabilities capabilities() const override { return {}; }
  VisibilityMatrix compute(const VisibilityProblem& problem, const Termination&, ProgressReporter&) override {
    if (fault_ == "throw") throw std::runtime_error("BVH build failed");
    VisibilityMatrix m;
    m.targets = problem.targets.size();
    m.rows.assign(problem.positions.size(), boost::dynamic_bitset<>(m.targets));
    if (fault_ == "wrong-shape" && !m.rows.empty()) m.rows.pop_back();
    if (fault_ == "short-row" && !m.rows.empty()) m.rows.front().resize(m.targets + 1);
    return m;
  }

 private:
  std::string fault_;
};

class FaultyProbe final : public ProbeModel {
 public:
  explicit FaultyProbe(const ParamValues& p) : fault_(p.getString("fault")) {}
  Segment segment() const override { return {}; }
  std::vector<FeatureAccessibility> analyse(const ProbeContext& ctx, std::span<const Feature> features) override {
    std::vector<FeatureAccessibility> out(features.size());
    for (auto& fa : out) fa.gac = fa.wgac = ctx.cones.full();
    if (fault_ == "wrong-count" && !out.empty()) out.pop_back();
    if (fault_ == "no-gac" && !out.empty()) out.front().gac = nullptr;
    if (fault_ == "points-without-cones" && !out.empty()) out.front().points = {Vec3::Zero()};
    return out;
  }
  std::vector<ProbePrimitive> geometry(const ProbeState&) const override { return {}; }
  nlohmann::json describe() const override { return nlohmann::json::object(); }

 private:
  std::string fault_;
};

const PluginManifest& manifest() {
  static const PluginManifest m{
      "faulty",
      {PluginFactory{"accessibility", "faulty-cones", AccessibilityBackend::kInterfaceId, "0.1", "misbehaves on purpose",
                     {ParamSpec::choice("fault", "throw", {"throw", "throw-int", "throw-on-obstacles", "wrong-count", "null", "nan", "none"}, "the fault")},
                     [](const ParamValues& p) -> Plugin* { return new FaultyCones(p); }},
       PluginFactory{"set-cover", "faulty-cover", SetCoverSolver::kInterfaceId, "0.1", "misbehaves on purpose",
                     {ParamSpec::choice("fault", "throw", {"throw", "out-of-range", "uncovered", "nan-cost"}, "the fault")},
                     [](const ParamValues& p) -> Plugin* { return new FaultyCover(p); }},
       PluginFactory{"visibility", "faulty-visibility", VisibilityBackend::kInterfaceId, "0.1", "misbehaves on purpose",
                     {ParamSpec::choice("fault", "throw", {"throw", "wrong-shape", "short-row"}, "the fault")},
                     [](const ParamValues& p) -> Plugin* { return new FaultyVisibility(p); }},
       PluginFactory{"probe", "faulty-probe", ProbeModel::kInterfaceId, "0.1", "misbehaves on purpose",
                     {ParamSpec::choice("fault", "wrong-count", {"wrong-count", "no-gac", "points-without-cones"}, "the fault")},
                     [](const ParamValues& p) -> Plugin* { return new FaultyProbe(p); }}}};
  return m;
}

}  // namespace
VANTAGE_PLUGIN_LIBRARY(manifest)
