#include "vantage/planning/ApproachCheck.h"

#include <chrono>

namespace vantage::planning {

ApproachCheck::ApproachCheck(std::shared_ptr<ApproachVerifier> verifier, const Scene& scene, const ProbeModel& probe,
                             const std::vector<Feature>& features, const std::vector<FeatureAccessibility>& cones,
                             const Termination& stop, std::function<void(const ApproachEvent&)> observer)
    : verifier_(std::move(verifier)), scene_(scene), probe_(probe), features_(features), cones_(cones), stop_(stop),
      observer_(std::move(observer)) {}

ApproachCheck::Key ApproachCheck::key(std::size_t f, const ProbeState& s) {
  return {f, s.tipDirection.x(), s.tipDirection.y(), s.tipDirection.z(), s.setupDirection.x(), s.setupDirection.y(),
          s.setupDirection.z()};
}

const ApproachOutcome& ApproachCheck::outcome(std::size_t f, const ProbeState& state) {
  const Key k = key(f, state);
  if (auto it = done_.find(k); it != done_.end()) return it->second;
  const auto t0 = std::chrono::steady_clock::now();
  const auto geometry = probe_.geometry(state);
  double observerSeconds = 0;
  ApproachOutcome out;
  out.verified = true;
  out.status = "verified";
  out.verifier = verifier_->pluginName();
  for (std::size_t i = 0; i < cones_[f].points.size(); ++i) {
    ApproachRequest req;
    req.scene = &scene_;
    req.probe = geometry;
    req.state = state;
    req.point = cones_[f].points[i];
    req.normal = i < features_[f].points.size() ? features_[f].points[i].normal : Vec3::Zero();
    ++calls_;
    const auto tp = std::chrono::steady_clock::now();
    ApproachResult r = verifier_->verify(req, stop_);
    if (observer_) {
      // The observer's own time (a benchmark repeating the request) is not verification time.
      const auto to = std::chrono::steady_clock::now();
      observer_({features_[f].name, i, req, r, std::chrono::duration<double>(to - tp).count()});
      observerSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - to).count();
    }
    if (i == 0) out.planner = r.planner;
    out.length += r.length;
    const bool ok = r.status == ApproachStatus::Verified;
    if (!ok) {
      out.verified = false;
      out.status = toString(r.status);
      out.reason = "point " + std::to_string(i) + ": " + r.reason;
    }
    out.points.push_back(std::move(r));
    if (!ok) break;  // one failing point fails the state
  }
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() - observerSeconds;
  return done_.emplace(k, std::move(out)).first->second;
}

std::optional<std::string> ApproachCheck::failure(std::size_t f, const ProbeState& state) {
  const ApproachOutcome& r = outcome(f, state);
  if (r.verified) return std::nullopt;
  return r.reason;
}

ApproachTotals ApproachCheck::totals() const {
  ApproachTotals t;
  t.calls = calls_;
  t.seconds = seconds_;
  t.verifier = verifier_->pluginName();
  t.obstacles = verifier_->obstacles(scene_);
  return t;
}

}  // namespace vantage::planning
