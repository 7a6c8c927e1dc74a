#include "ApproachCheck.h"

#include <chrono>

#include "Job.h"

namespace vantage::app {

ApproachCheck::ApproachCheck(std::shared_ptr<ApproachVerifier> verifier, const Scene& scene, const ProbeModel& probe,
                             const std::vector<Feature>& features, const std::vector<FeatureAccessibility>& results,
                             const Termination& stop, std::function<void(const ApproachEvent&)> observer)
    : verifier_(std::move(verifier)), scene_(scene), probe_(probe), features_(features), results_(results), stop_(stop),
      observer_(std::move(observer)) {}

ApproachCheck::Key ApproachCheck::key(std::size_t f, const ProbeState& s) {
  return {f, s.tipDirection.x(), s.tipDirection.y(), s.tipDirection.z(), s.setupDirection.x(), s.setupDirection.y(),
          s.setupDirection.z()};
}

nlohmann::json ApproachCheck::report(std::size_t f, const ProbeState& state) {
  const Key k = key(f, state);
  if (auto it = done_.find(k); it != done_.end()) return it->second;
  const auto t0 = std::chrono::steady_clock::now();
  const auto geometry = probe_.geometry(state);
  double observerSeconds = 0;
  nlohmann::json points = nlohmann::json::array();
  std::string status = "verified", reason;
  double length = 0;
  nlohmann::json firstPath = nlohmann::json::array(), firstRetract = nlohmann::json::array();
  std::string planner;
  for (std::size_t i = 0; i < results_[f].points.size(); ++i) {
    ApproachRequest req;
    req.scene = &scene_;
    req.probe = geometry;
    req.state = state;
    req.point = results_[f].points[i];
    req.normal = i < features_[f].points.size() ? features_[f].points[i].normal : Vec3::Zero();
    ++calls_;
    const auto tp = std::chrono::steady_clock::now();
    const ApproachResult r = verifier_->verify(req, stop_);
    if (observer_) {
      // The observer's own time (a benchmark repeating the request) is not verification time.
      const auto to = std::chrono::steady_clock::now();
      observer_({features_[f].name, i, req, r, std::chrono::duration<double>(to - tp).count()});
      observerSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - to).count();
    }
    nlohmann::json path = nlohmann::json::array(), retract = nlohmann::json::array();
    for (const auto& p : r.path) path.push_back(toJson(p));
    for (const auto& p : r.retract) retract.push_back(toJson(p));
    if (i == 0) {
      firstPath = path;
      firstRetract = retract;
      planner = r.planner;
    }
    length += r.length;
    points.push_back({{"status", toString(r.status)}, {"planner", r.planner}, {"length", r.length}, {"path", path},
                      {"retract", retract}, {"reason", r.reason}});
    if (r.status != ApproachStatus::Verified) {
      status = toString(r.status);
      reason = "point " + std::to_string(i) + ": " + r.reason;
      break;  // one failing point fails the state
    }
  }
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() - observerSeconds;
  nlohmann::json out = {{"status", status},   {"planner", planner}, {"length", length},
                        {"path", firstPath},  {"retract", firstRetract}, {"points", points}, {"reason", reason},
                        {"verifier", verifier_->pluginName()}};
  done_[k] = out;
  return out;
}

std::optional<std::string> ApproachCheck::failure(std::size_t f, const ProbeState& state) {
  const auto r = report(f, state);
  if (r["status"] == "verified") return std::nullopt;
  return r["reason"].get<std::string>();
}

}  // namespace vantage::app
