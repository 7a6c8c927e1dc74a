#include "vantage/planning/ApproachCheck.h"

#include <chrono>
#include <set>

#include "vantage/planning/Distribution.h"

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

std::vector<ApproachRequest> ApproachCheck::requests(std::size_t f, const ProbeState& state) const {
  const auto geometry = probe_.geometry(state);
  std::vector<ApproachRequest> out;
  for (std::size_t i = 0; i < cones_[f].points.size(); ++i) {
    ApproachRequest req;
    req.scene = &scene_;
    req.probe = geometry;
    req.state = state;
    req.point = cones_[f].points[i];
    req.normal = i < features_[f].points.size() ? features_[f].points[i].normal : Vec3::Zero();
    out.push_back(std::move(req));
  }
  return out;
}

const ApproachOutcome& ApproachCheck::record(std::size_t f, const ProbeState& state, std::vector<ApproachResult> results) {
  ApproachOutcome out;
  out.verified = true;
  out.status = "verified";
  out.verifier = verifier_->pluginName();
  for (std::size_t i = 0; i < results.size(); ++i) {
    ApproachResult& r = results[i];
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
  return done_.insert_or_assign(key(f, state), std::move(out)).first->second;
}

const ApproachOutcome& ApproachCheck::outcome(std::size_t f, const ProbeState& state) {
  if (auto it = done_.find(key(f, state)); it != done_.end()) return it->second;
  const auto t0 = std::chrono::steady_clock::now();
  double observerSeconds = 0;
  std::vector<ApproachResult> results;
  const std::vector<ApproachRequest> asked = requests(f, state);
  for (std::size_t i = 0; i < asked.size(); ++i) {
    ++calls_;
    const auto tp = std::chrono::steady_clock::now();
    results.push_back(verifier_->verify(asked[i], stop_));
    if (observer_) {
      // The observer's own time (a benchmark repeating the request) is not verification time.
      const auto to = std::chrono::steady_clock::now();
      observer_({features_[f].name, i, asked[i], results.back(), std::chrono::duration<double>(to - tp).count()});
      observerSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - to).count();
    }
    if (results.back().status != ApproachStatus::Verified) break;  // one failing point fails the state
  }
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() - observerSeconds;
  return record(f, state, std::move(results));
}

void ApproachCheck::prefetch(const std::vector<std::pair<std::size_t, ProbeState>>& pairs, Cluster* cluster,
                             ProgressReporter& progress) {
  if (!distributed(cluster) || observer_) return;
  std::vector<std::pair<std::size_t, ProbeState>> asked;
  std::set<Key> seen;
  for (const auto& [f, state] : pairs)
    if (!done_.count(key(f, state)) && seen.insert(key(f, state)).second) asked.emplace_back(f, state);
  if (asked.empty()) return;
  std::vector<std::vector<ApproachRequest>> items;
  for (const auto& [f, state] : asked) items.push_back(requests(f, state));
  auto answers = dealtApproaches(*cluster, *verifier_, items, "approach checks", stop_, progress);
  for (std::size_t k = 0; k < asked.size(); ++k) {
    calls_ += answers[k].results.size();
    for (double s : answers[k].seconds) seconds_ += s;
    record(asked[k].first, asked[k].second, std::move(answers[k].results));
  }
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
