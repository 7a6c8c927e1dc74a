#include "vantage/Guard.h"

#include <cmath>
#include <numbers>

#include "vantage/Error.h"

namespace vantage {

void adoptIdentity(Plugin& to, const Plugin& from) {
  to.name_ = from.name_;
  to.version_ = from.version_;
  to.params_ = from.params_;
}

namespace {

/// Runs a plugin call; exceptions that are not vantage errors become PluginErrors naming it.
template <class F>
auto call(const std::string& who, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const Error&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw PluginError(who + " ran out of memory");
  } catch (const std::exception& e) {
    throw PluginError(who + " failed: " + e.what());
  } catch (...) {
    throw PluginError(who + " failed with an exception that is not a std::exception");
  }
}

std::string describe(const std::string& kind, const Plugin& p) { return kind + " '" + p.pluginName() + "'"; }

class GuardedAccessibility final : public AccessibilityBackend {
 public:
  explicit GuardedAccessibility(std::shared_ptr<AccessibilityBackend> inner)
      : inner_(std::move(inner)), who_(describe("accessibility backend", *inner_)) {
    adoptIdentity(*this, *inner_);
  }
  AccessibilityCapabilities capabilities() const override { return call(who_, [&] { return inner_->capabilities(); }); }
  SamplingPolicy policy() const override { return call(who_, [&] { return inner_->policy(); }); }
  void setObstacles(const ObstacleSet& obstacles) override {
    call(who_, [&] { inner_->setObstacles(obstacles); });
  }
  std::vector<ConePtr> pointCones(const AccessibilityQuery& query, const ConeRepresentation& cones, const Termination& stop,
                                  ProgressReporter& progress) override {
    auto out = call(who_, [&] { return inner_->pointCones(query, cones, stop, progress); });
    checkCones(who_, out, query.points.size(), cones.pluginName());
    return out;
  }
  std::vector<ConePtr> faceCones(const FaceQuery& query, const ConeRepresentation& cones, const Termination& stop,
                                 ProgressReporter& progress) override {
    auto out = call(who_, [&] { return inner_->faceCones(query, cones, stop, progress); });
    checkCones(who_, out, query.faces.size(), cones.pluginName());
    return out;
  }

 private:
  std::shared_ptr<AccessibilityBackend> inner_;
  std::string who_;
};

class GuardedSetCover final : public SetCoverSolver {
 public:
  explicit GuardedSetCover(std::shared_ptr<SetCoverSolver> inner)
      : inner_(std::move(inner)), who_(describe("set-cover solver", *inner_)) {
    adoptIdentity(*this, *inner_);
  }
  SetCoverCapabilities capabilities() const override { return call(who_, [&] { return inner_->capabilities(); }); }
  SetCoverResult solve(const SetCoverProblem& problem, const Termination& stop) override {
    SetCoverResult r = call(who_, [&] { return inner_->solve(problem, stop); });
    for (std::size_t i = 0; i < r.chosen.size(); ++i) {
      if (r.chosen[i] >= problem.rows.size())
        throw PluginError(who_ + " chose row " + std::to_string(r.chosen[i]) + " of a problem with " +
                          std::to_string(problem.rows.size()) + " rows");
      if (i > 0 && r.chosen[i] <= r.chosen[i - 1]) throw PluginError(who_ + " returned chosen rows that are not ascending and distinct");
    }
    if (!std::isfinite(r.cost) || !std::isfinite(r.lowerBound) || r.lowerBound > r.cost + 1e-9 * std::max(1.0, std::abs(r.cost)))
      throw PluginError(who_ + " returned a cost of " + std::to_string(r.cost) + " with a lower bound of " +
                        std::to_string(r.lowerBound));
    if (r.status == SetCoverStatus::Optimal || r.status == SetCoverStatus::Feasible) {
      boost::dynamic_bitset<> covered(problem.columns);
      for (auto k : r.chosen) covered |= problem.rows[k];
      if (!covered.all())
        throw PluginError(who_ + " returned a cover that leaves column " + std::to_string((~covered).find_first()) +
                          " uncovered");
    }
    return r;
  }

 private:
  std::shared_ptr<SetCoverSolver> inner_;
  std::string who_;
};

class GuardedVisibility final : public VisibilityBackend {
 public:
  explicit GuardedVisibility(std::shared_ptr<VisibilityBackend> inner)
      : inner_(std::move(inner)), who_(describe("visibility backend", *inner_)) {
    adoptIdentity(*this, *inner_);
  }
  VisibilityCapabilities capabilities() const override { return call(who_, [&] { return inner_->capabilities(); }); }
  VisibilityMatrix compute(const VisibilityProblem& problem, const Termination& stop, ProgressReporter& progress) override {
    VisibilityMatrix m = call(who_, [&] { return inner_->compute(problem, stop, progress); });
    if (m.targets != problem.targets.size() || m.rows.size() != problem.positions.size())
      throw PluginError(who_ + " returned a matrix of " + std::to_string(m.rows.size()) + " x " + std::to_string(m.targets) +
                        " for " + std::to_string(problem.positions.size()) + " positions and " +
                        std::to_string(problem.targets.size()) + " targets");
    for (std::size_t i = 0; i < m.rows.size(); ++i)
      if (m.rows[i].size() != m.targets)
        throw PluginError(who_ + " returned row " + std::to_string(i) + " of " + std::to_string(m.rows[i].size()) +
                          " targets, expected " + std::to_string(m.targets));
    return m;
  }

 private:
  std::shared_ptr<VisibilityBackend> inner_;
  std::string who_;
};

class GuardedApproach final : public ApproachVerifier {
 public:
  explicit GuardedApproach(std::shared_ptr<ApproachVerifier> inner)
      : inner_(std::move(inner)), who_(describe("approach verifier", *inner_)) {
    adoptIdentity(*this, *inner_);
  }
  ApproachResult verify(const ApproachRequest& request, const Termination& stop) override {
    ApproachResult r = call(who_, [&] { return inner_->verify(request, stop); });
    for (const auto* list : {&r.path, &r.retract})
      for (const Vec3& p : *list)
        if (!p.allFinite()) throw PluginError(who_ + " returned a path with a NaN or infinite waypoint");
    if (r.status == ApproachStatus::Verified && r.path.empty())
      throw PluginError(who_ + " verified an approach without a path");
    if (r.status == ApproachStatus::Verified && request.start) {
      // A transit runs from its start to its point, with no retract.
      const double tolerance = 1e-9 * (1.0 + request.start->norm() + request.point.norm());
      if ((r.path.front() - *request.start).norm() > tolerance || (r.path.back() - request.point).norm() > tolerance)
        throw PluginError(who_ + " verified a transit whose path does not run from the request's start to its point");
    }
    if (!std::isfinite(r.length) || r.length < 0) throw PluginError(who_ + " returned a path length of " + std::to_string(r.length));
    return r;
  }
  std::vector<ApproachObstacle> obstacles(const Scene& scene) override {
    return call(who_, [&] { return inner_->obstacles(scene); });
  }

 private:
  std::shared_ptr<ApproachVerifier> inner_;
  std::string who_;
};

}  // namespace

void checkCones(const std::string& who, const std::vector<ConePtr>& cones, std::size_t expected,
                const std::string& representation) {
  if (cones.size() != expected)
    throw PluginError(who + " returned " + std::to_string(cones.size()) + " cones for " + std::to_string(expected) +
                      " queries");
  for (std::size_t i = 0; i < cones.size(); ++i) {
    if (!cones[i]) throw PluginError(who + " returned no cone (null) for query " + std::to_string(i));
    if (cones[i]->representation() != representation)
      throw PluginError(who + " returned a " + cones[i]->representation() + " cone for query " + std::to_string(i) +
                        ", expected " + representation);
    // The solid angle of every 64th cone: computing it for each (6N^2 pixels) would cost a
    // fast backend a quarter of its time at N = 256.
    if (i % 64 != 0) continue;
    const double omega = cones[i]->solidAngle();
    if (!(omega >= -1e-9 && omega <= 4 * std::numbers::pi + 1e-9))
      throw PluginError(who + " returned a cone with a solid angle of " + std::to_string(omega) + " sr for query " +
                        std::to_string(i) + " (expected [0, 4 pi])");
  }
}

std::vector<FeatureAccessibility> analyseChecked(ProbeModel& probe, const ProbeContext& context,
                                                 std::span<const Feature> features) {
  const std::string who = describe("probe", probe);
  auto out = call(who, [&] { return probe.analyse(context, features); });
  if (out.size() != features.size())
    throw PluginError(who + " returned " + std::to_string(out.size()) + " results for " + std::to_string(features.size()) +
                      " features");
  const std::string rep = context.cones.pluginName();
  for (std::size_t f = 0; f < out.size(); ++f) {
    const std::string of = who + " (feature '" + features[f].name + "')";
    checkCones(of, {out[f].gac, out[f].wgac}, 2, rep);
    if (out[f].pointCones.size() != out[f].points.size())
      throw PluginError(of + " returned " + std::to_string(out[f].pointCones.size()) + " point cones for " +
                        std::to_string(out[f].points.size()) + " points");
    checkCones(of, out[f].pointCones, out[f].points.size(), rep);
    for (const Vec3& p : out[f].points)
      if (!p.allFinite()) throw PluginError(of + " returned a NaN or infinite tip-centre point");
  }
  return out;
}

std::shared_ptr<AccessibilityBackend> guarded(std::shared_ptr<AccessibilityBackend> backend) {
  return std::make_shared<GuardedAccessibility>(std::move(backend));
}
std::shared_ptr<SetCoverSolver> guarded(std::shared_ptr<SetCoverSolver> solver) {
  return std::make_shared<GuardedSetCover>(std::move(solver));
}
std::shared_ptr<VisibilityBackend> guarded(std::shared_ptr<VisibilityBackend> backend) {
  return std::make_shared<GuardedVisibility>(std::move(backend));
}
std::shared_ptr<ApproachVerifier> guarded(std::shared_ptr<ApproachVerifier> verifier) {
  return std::make_shared<GuardedApproach>(std::move(verifier));
}

namespace {
class GuardedExporter final : public PlanExporter {
 public:
  explicit GuardedExporter(std::shared_ptr<PlanExporter> inner) : inner_(std::move(inner)), who_(describe("exporter", *inner_)) {
    adoptIdentity(*this, *inner_);
  }
  std::vector<std::string> schemas() const override { return call(who_, [&] { return inner_->schemas(); }); }
  std::vector<std::filesystem::path> write(const nlohmann::json& report, const std::filesystem::path& dir) const override {
    auto files = call(who_, [&] { return inner_->write(report, dir); });
    // Every file it names exists, inside the output folder.
    const auto root = std::filesystem::weakly_canonical(dir);
    for (const auto& f : files) {
      std::error_code ec;
      const auto at = std::filesystem::weakly_canonical(f, ec);
      const auto rel = at.lexically_relative(root);
      if (ec || rel.empty() || *rel.begin() == ".." || !std::filesystem::is_regular_file(at, ec))
        throw PluginError(who_ + " returned '" + f.string() + "', which is not a file it wrote in " + dir.string());
    }
    return files;
  }

 private:
  std::shared_ptr<PlanExporter> inner_;
  std::string who_;
};
}  // namespace

std::shared_ptr<PlanExporter> guarded(std::shared_ptr<PlanExporter> exporter) {
  return std::make_shared<GuardedExporter>(std::move(exporter));
}

}  // namespace vantage
