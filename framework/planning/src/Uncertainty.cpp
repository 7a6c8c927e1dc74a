// Tracker measurement uncertainty (vantage/planning/Uncertainty.h): the error model, the network
// simulated as it is measured and registered, and its Monte Carlo estimate.
#include "vantage/planning/Uncertainty.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <random>

#include <Eigen/Geometry>

#include "vantage/Error.h"

namespace vantage::planning {
namespace {

/// Two unit vectors across the beam.
std::pair<Vec3, Vec3> across(const Vec3& beam) {
  const Vec3 helper = std::abs(beam.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 u = beam.cross(helper).normalized();
  return {u, beam.cross(u)};
}

}  // namespace

BeamSigma beamSigma(const TrackerErrorModel& model, const Vec3& station, const MeasurementTarget& point) {
  const Vec3 beam = point.point - station;
  const double d = beam.norm();
  double factor = 1.0;
  if (point.normal.squaredNorm() > 0 && d > 0) {
    const double cosTheta = std::clamp(point.normal.dot(-beam / d), -1.0, 1.0);
    factor += model.incidencePenalty * (1.0 - std::abs(cosTheta));
  }
  return {0.5 * (model.rangeConstant + model.rangeProportional * d) * factor, 0.5 * model.angular * d};
}

double pointUncertainty(const TrackerErrorModel& model, const Vec3& station, const MeasurementTarget& point) {
  const BeamSigma s = beamSigma(model, station, point);
  return 2.0 * std::sqrt(s.along * s.along + 2.0 * s.across * s.across);
}

std::size_t NetworkSimulation::noiseSize() const {
  std::size_t n = 0;
  for (const auto& refs : seen) n += 3 * refs.size();
  for (int s : stationOf) n += s >= 0 ? 3 : 0;
  return n;
}

std::vector<Vec3> NetworkSimulation::measure(const std::vector<double>& noise) const {
  if (noise.size() != noiseSize())
    throw InputError("", "network simulation: " + std::to_string(noise.size()) + " noise numbers for " + std::to_string(noiseSize()));
  std::size_t at = 0;
  auto measured = [&](std::size_t s, const MeasurementTarget& p) {
    const BeamSigma sigma = beamSigma(model, stations[s], p);
    const Vec3 beam = (p.point - stations[s]).normalized();
    const auto [u, w] = across(beam);
    const Vec3 q = p.point + sigma.along * noise[at] * beam + sigma.across * (noise[at + 1] * u + noise[at + 2] * w);
    at += 3;
    return q;
  };
  // Every station's measurements in its own frame (which is the true frame, disturbed).
  std::vector<std::map<std::size_t, Vec3>> refs(stations.size());
  std::vector<Vec3> out(targets.size(), Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
  std::vector<std::vector<std::pair<std::size_t, Vec3>>> own(stations.size());
  for (std::size_t s = 0; s < stations.size(); ++s) {
    for (auto k : seen[s]) refs[s][k] = measured(s, references[k]);
    for (std::size_t j = 0; j < targets.size(); ++j)
      if (stationOf[j] == static_cast<int>(s)) own[s].push_back({j, measured(s, targets[j])});
  }
  // The registrations, parents first, chained to the root's frame.
  std::vector<Isometry3> toRoot(stations.size(), Isometry3::Identity());
  for (auto s : order) {
    if (parent[s] < 0) continue;
    const auto p = static_cast<std::size_t>(parent[s]);
    Eigen::Matrix3Xd src(3, static_cast<Eigen::Index>(shared[s].size())), dst(3, static_cast<Eigen::Index>(shared[s].size()));
    for (std::size_t k = 0; k < shared[s].size(); ++k) {
      src.col(static_cast<Eigen::Index>(k)) = refs[s].at(shared[s][k]);
      dst.col(static_cast<Eigen::Index>(k)) = toRoot[p] * refs[p].at(shared[s][k]);
    }
    toRoot[s].matrix() = Eigen::umeyama(src, dst, false);
  }
  for (std::size_t s = 0; s < stations.size(); ++s)
    for (const auto& [j, q] : own[s]) out[j] = toRoot[s] * q;
  return out;
}

NetworkSimulation networkSimulation(const TrackerErrorModel& model, const std::vector<Vec3>& positions,
                                    const std::vector<std::size_t>& stations, const std::vector<MeasurementTarget>& targets,
                                    const std::vector<int>& stationOf, const std::vector<MeasurementTarget>& references,
                                    const std::vector<boost::dynamic_bitset<>>& referenceRows,
                                    const std::vector<StationLink>& links) {
  NetworkSimulation net;
  net.model = model;
  net.targets = targets;
  net.stationOf = stationOf;
  net.references = references;
  const std::size_t n = stations.size();
  for (auto s : stations) net.stations.push_back(positions.at(s));
  net.seen.assign(n, {});
  // Only the points a registration uses are simulated: the others change nothing.
  std::vector<std::vector<std::pair<std::size_t, const StationLink*>>> next(n);
  for (const auto& l : links) {
    next.at(l.a).push_back({l.b, &l});
    next.at(l.b).push_back({l.a, &l});
  }
  net.parent.assign(n, -1);
  net.shared.assign(n, {});
  std::vector<char> done(n, 0);
  // Breadth-first from the station with most links (the first such), then from any station left.
  std::vector<std::size_t> roots(n);
  for (std::size_t s = 0; s < n; ++s) roots[s] = s;
  std::stable_sort(roots.begin(), roots.end(), [&](auto a, auto b) { return next[a].size() > next[b].size(); });
  for (auto root : roots) {
    if (done[root]) continue;
    done[root] = 1;
    std::deque<std::size_t> queue{root};
    while (!queue.empty()) {
      const std::size_t u = queue.front();
      queue.pop_front();
      net.order.push_back(u);
      for (const auto& [v, link] : next[u]) {
        if (done[v]) continue;
        done[v] = 1;
        net.parent[v] = static_cast<int>(u);
        net.shared[v] = link->shared;
        queue.push_back(v);
      }
    }
  }
  for (std::size_t s = 0; s < n; ++s) {
    std::vector<std::size_t> used = net.shared[s];
    for (const auto& [v, link] : next[s])
      if (net.parent[v] == static_cast<int>(s)) used.insert(used.end(), link->shared.begin(), link->shared.end());
    std::sort(used.begin(), used.end());
    used.erase(std::unique(used.begin(), used.end()), used.end());
    for (auto k : used)
      if (!referenceRows.at(stations[s]).test(k))
        throw InputError("", "network simulation: station " + std::to_string(s) + " registers by reference point '" +
                                 references.at(k).name + "', which it does not see");
    net.seen[s] = used;
  }
  return net;
}

std::vector<double> monteCarloUncertainty(const NetworkSimulation& network, std::size_t samples, std::uint64_t seed,
                                          const Termination& stop) {
  std::vector<double> sum(network.targets.size(), 0.0);
  std::mt19937_64 random(seed);
  std::normal_distribution<double> normal;
  std::vector<double> noise(network.noiseSize());
  for (std::size_t k = 0; k < samples; ++k) {
    if (k % 64 == 63 && stop()) throw InterruptedError("stopped in the Monte Carlo simulation of the network");
    for (auto& z : noise) z = normal(random);
    const auto got = network.measure(noise);
    for (std::size_t j = 0; j < got.size(); ++j)
      if (network.stationOf[j] >= 0) sum[j] += (got[j] - network.targets[j].point).squaredNorm();
  }
  std::vector<double> out(network.targets.size(), std::numeric_limits<double>::quiet_NaN());
  for (std::size_t j = 0; j < out.size(); ++j)
    if (network.stationOf[j] >= 0 && samples > 0) out[j] = 2.0 * std::sqrt(sum[j] / static_cast<double>(samples));
  return out;
}

}  // namespace vantage::planning
