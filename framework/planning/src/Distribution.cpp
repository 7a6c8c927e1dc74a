// Runs over several processes (vantage/planning/Distribution.h): the chunks' encodings and the
// tasks a served process computes.
#include "vantage/planning/Distribution.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <memory>

#include <nlohmann/json.hpp>

#include "vantage/Guard.h"
#include "vantage/planning/Calibration.h"
#include "vantage/planning/Steps.h"

namespace vantage::planning {

Cluster::~Cluster() = default;

bool distributed(const Cluster* cluster) { return cluster != nullptr && cluster->ranks() > 1; }

namespace {

using Json = nlohmann::json;

std::vector<std::uint8_t> doubles(const std::vector<Vec3>& points) {
  std::vector<std::uint8_t> out(points.size() * 3 * sizeof(double));
  for (std::size_t i = 0; i < points.size(); ++i)
    for (int k = 0; k < 3; ++k) std::memcpy(out.data() + (3 * i + static_cast<std::size_t>(k)) * sizeof(double), &points[i][k], sizeof(double));
  return out;
}

std::vector<Vec3> points(const Json& j, const char* what) {
  if (!j.is_binary() || j.get_binary().size() % (3 * sizeof(double)) != 0)
    throw InputError("", std::string("a distributed chunk's ") + what + " are not a list of points");
  const auto& b = j.get_binary();
  std::vector<Vec3> out(b.size() / (3 * sizeof(double)));
  for (std::size_t i = 0; i < out.size(); ++i)
    for (int k = 0; k < 3; ++k) std::memcpy(&out[i][k], b.data() + (3 * i + static_cast<std::size_t>(k)) * sizeof(double), sizeof(double));
  return out;
}

// A cone as its report form, and, where that rounds, its exact form beside it.
Json cone(const ConePtr& c) {
  if (!c) return nullptr;
  Json j = {{"report", c->serialize()}};
  if (const auto* exact = dynamic_cast<const ExactConeForm*>(c.get())) j["exact"] = exact->exactForm();
  return j;
}

ConePtr cone(const Json& j, const ConeRepresentation& cones) {
  if (j.is_null()) return nullptr;
  if (j.contains("exact")) {
    const auto* reader = dynamic_cast<const ExactConeReader*>(&cones);
    if (!reader)
      throw PluginError("cone representation '" + cones.pluginName() + "' cannot read the exact cones another rank sent");
    return reader->fromExactForm(j.at("exact").get<std::string>(), j.at("report"));
  }
  return cones.deserialize(j.at("report"));
}

std::string bytes(const Json& j) {
  const auto v = Json::to_cbor(j);
  return std::string(v.begin(), v.end());
}

// A bit string (its count travels apart).
Json bitsOf(const boost::dynamic_bitset<>& bits) {
  std::vector<std::uint8_t> b((bits.size() + 7) / 8, 0);
  for (std::size_t c = bits.find_first(); c != boost::dynamic_bitset<>::npos; c = bits.find_next(c))
    b[c / 8] = static_cast<std::uint8_t>(b[c / 8] | (1u << (c % 8)));
  return Json::binary(std::move(b));
}

boost::dynamic_bitset<> bitsetOf(const Json& j, std::size_t count, const char* what) {
  if (!j.is_binary() || j.get_binary().size() != (count + 7) / 8)
    throw InputError("", std::string("a distributed chunk's ") + what + " has the wrong length");
  const auto& b = j.get_binary();
  boost::dynamic_bitset<> bits(count);
  for (std::size_t c = 0; c < count; ++c)
    if (b[c / 8] & (1u << (c % 8))) bits.set(c);
  return bits;
}

Json parsed(const std::string& bytes, const char* what) {
  try {
    return Json::from_cbor(bytes.begin(), bytes.end());
  } catch (const Json::exception& e) {
    throw InputError("", std::string("a distributed chunk's ") + what + " could not be read: " + e.what());
  }
}

}  // namespace

std::string encodeAccessibility(const std::vector<FeatureAccessibility>& results) {
  Json list = Json::array();
  for (const auto& r : results) {
    Json pointCones = Json::array();
    for (const auto& c : r.pointCones) pointCones.push_back(cone(c));
    list.push_back({{"gac", cone(r.gac)},
                    {"wgac", cone(r.wgac)},
                    {"point_cones", std::move(pointCones)},
                    {"points", Json::binary(doubles(r.points))},
                    {"tip_cone", cone(r.tipCone)},
                    {"tip_samples", Json::binary(doubles(r.tipSamples))},
                    {"extra", r.extra}});
  }
  return bytes(list);
}

std::vector<FeatureAccessibility> decodeAccessibility(const std::string& data, const ConeRepresentation& cones) {
  const Json list = parsed(data, "cones");
  std::vector<FeatureAccessibility> out;
  try {
    for (const auto& j : list) {
      FeatureAccessibility r;
      r.gac = cone(j.at("gac"), cones);
      r.wgac = cone(j.at("wgac"), cones);
      for (const auto& c : j.at("point_cones")) r.pointCones.push_back(cone(c, cones));
      r.points = points(j.at("points"), "points");
      r.tipCone = cone(j.at("tip_cone"), cones);
      r.tipSamples = points(j.at("tip_samples"), "tip samples");
      r.extra = j.at("extra");
      out.push_back(std::move(r));
    }
  } catch (const Json::exception& e) {
    throw InputError("", std::string("a distributed chunk's cones could not be read: ") + e.what());
  }
  return out;
}

TaskHandler inspectionTasks(const InspectionProblem& given, const Termination& stop) {
  struct State {
    InspectionProblem problem;
    Termination stop;
  };
  auto state = std::make_shared<State>(State{guardedPlugins(given), stop});
  // The backend's obstacles are set before the first chunk comes, while rank 0 sets its own.
  state->problem.backend->setObstacles(ObstacleSet::all(*state->problem.scene));
  // The accessible features' results of the last bent-states deal, read once.
  struct Accessible {
    std::string common;
    std::vector<FeatureAccessibility> results;
  };
  auto accessible = std::make_shared<Accessible>();
  return [state, accessible](const std::string& task, const std::string& common, const std::string& payload) -> std::string {
    if (task == "cones") return coneChunk(state->problem, state->stop, payload);
    if (task == "bent-states") {
      if (accessible->common != common || accessible->results.empty()) {
        accessible->results = decodeAccessibility(common, *state->problem.cones);
        accessible->common = common;
      }
      return bentStatesChunk(state->problem, accessible->results, state->stop, payload);
    }
    if (task == "approach") {
      if (!state->problem.approach) throw PluginError("an inspection run without an approach verifier was dealt approach checks");
      return approachChunk(*state->problem.approach, *state->problem.scene, state->stop, payload);
    }
    throw PluginError("an inspection run has no distributed task '" + task + "'");
  };
}

std::string coneRange(std::size_t first, std::size_t last) { return bytes({{"first", first}, {"last", last}}); }

std::string coneChunk(const InspectionProblem& problem, const Termination& stop, const std::string& payload) {
  const Json range = parsed(payload, "range");
  std::size_t first = 0, last = 0;
  try {
    first = range.at("first").get<std::size_t>();
    last = range.at("last").get<std::size_t>();
  } catch (const Json::exception& e) {
    throw InputError("", std::string("a distributed chunk's range could not be read: ") + e.what());
  }
  if (first > last || last > problem.features.size())
    throw InputError("", "a distributed chunk names features " + std::to_string(first) + " to " + std::to_string(last) +
                             " of " + std::to_string(problem.features.size()));
  const ProbeContext ctx{*problem.scene, *problem.backend, *problem.cones, stop, NullProgress::instance()};
  return encodeAccessibility(
      analyseChecked(*problem.probe, ctx, std::span<const Feature>(problem.features).subspan(first, last - first)));
}

std::string bentStatesChunk(const InspectionProblem& problem, const std::vector<FeatureAccessibility>& accessible,
                            const Termination& stop, const std::string& payload) {
  const std::vector<Vec3> setups = decodePositions(payload);
  ProbeModel& probe = *problem.probe;
  std::vector<std::vector<ProbeState>> states;
  for (const Vec3& v : setups) states.push_back(probe.states(v, accessible));
  const ProbeContext ctx{*problem.scene, *problem.backend, *problem.cones, stop, NullProgress::instance()};
  return encodeUsableStates(probe.usableStatesBatch(ctx, accessible, setups, states));
}

std::string encodeUsableStates(const std::vector<std::vector<boost::dynamic_bitset<>>>& usable) {
  Json list = Json::array();
  for (const auto& setup : usable) {
    Json features = Json::array();
    for (const auto& bits : setup) features.push_back({{"states", bits.size()}, {"usable", bitsOf(bits)}});
    list.push_back(std::move(features));
  }
  return bytes(list);
}

std::vector<std::vector<boost::dynamic_bitset<>>> decodeUsableStates(const std::string& data, std::size_t setups,
                                                                     std::size_t features) {
  const Json list = parsed(data, "usable states");
  std::vector<std::vector<boost::dynamic_bitset<>>> out;
  try {
    if (!list.is_array() || list.size() != setups)
      throw InputError("", "a distributed chunk's usable states are not one list per setup");
    for (std::size_t s = 0; s < list.size(); ++s) {
      if (!list[s].is_array() || list[s].size() != features)
        throw InputError("", "a distributed chunk's usable states do not have one set per feature");
      std::vector<boost::dynamic_bitset<>> setup;
      // (A probe's set of the wrong size is refused where the sets are used, as on one process.)
      for (const auto& f : list[s]) setup.push_back(bitsetOf(f.at("usable"), f.at("states").get<std::size_t>(), "usable states"));
      out.push_back(std::move(setup));
    }
  } catch (const Json::exception& e) {
    throw InputError("", std::string("a distributed chunk's usable states could not be read: ") + e.what());
  }
  return out;
}

namespace {

Json vec(const Vec3& v) { return Json::binary(doubles({v})); }

Vec3 vecOf(const Json& j, const char* what) {
  const auto p = points(j, what);
  if (p.size() != 1) throw InputError("", std::string("a distributed chunk's ") + what + " is not one point");
  return p[0];
}

ApproachStatus statusOf(const std::string& name) {
  for (auto s : {ApproachStatus::Verified, ApproachStatus::NoPath, ApproachStatus::InvalidGoal, ApproachStatus::InvalidStart,
                 ApproachStatus::Timeout})
    if (name == toString(s)) return s;
  throw InputError("", "a distributed chunk's approach result has an unknown status '" + name + "'");
}

}  // namespace

std::string encodeApproachItems(const std::vector<std::vector<ApproachRequest>>& items) {
  Json list = Json::array();
  for (const auto& item : items) {
    Json requests = Json::array();
    for (const auto& q : item) {
      Json probe = Json::array();
      for (const auto& p : q.probe)
        probe.push_back({{"sphere", p.shape == ProbePrimitive::Shape::Sphere},
                         {"part", p.part},
                         {"from", vec(p.from)},
                         {"to", vec(p.to)},
                         {"radius", p.radius}});
      Json r = {{"probe", std::move(probe)},
                {"setup", vec(q.state.setupDirection)},
                {"tip", vec(q.state.tipDirection)},
                {"indexed", q.state.indexed},
                {"a", q.state.headA},
                {"b", q.state.headB},
                {"point", vec(q.point)},
                {"normal", vec(q.normal)}};
      if (q.start) r["start"] = vec(*q.start);
      requests.push_back(std::move(r));
    }
    list.push_back(std::move(requests));
  }
  return bytes(list);
}

std::vector<std::vector<ApproachRequest>> decodeApproachItems(const std::string& data, const Scene& scene) {
  const Json list = parsed(data, "approach requests");
  std::vector<std::vector<ApproachRequest>> out;
  try {
    for (const auto& item : list) {
      std::vector<ApproachRequest> requests;
      for (const auto& r : item) {
        ApproachRequest q;
        q.scene = &scene;
        for (const auto& p : r.at("probe")) {
          ProbePrimitive prim;
          prim.shape = p.at("sphere").get<bool>() ? ProbePrimitive::Shape::Sphere : ProbePrimitive::Shape::Capsule;
          prim.part = p.at("part").get<std::string>();
          prim.from = vecOf(p.at("from"), "probe part");
          prim.to = vecOf(p.at("to"), "probe part");
          prim.radius = p.at("radius").get<double>();
          q.probe.push_back(std::move(prim));
        }
        q.state.setupDirection = vecOf(r.at("setup"), "setup direction");
        q.state.tipDirection = vecOf(r.at("tip"), "tip direction");
        q.state.indexed = r.at("indexed").get<bool>();
        q.state.headA = r.at("a").get<double>();
        q.state.headB = r.at("b").get<double>();
        q.point = vecOf(r.at("point"), "point");
        q.normal = vecOf(r.at("normal"), "normal");
        if (r.contains("start")) q.start = vecOf(r.at("start"), "start");
        requests.push_back(std::move(q));
      }
      out.push_back(std::move(requests));
    }
  } catch (const Json::exception& e) {
    throw InputError("", std::string("a distributed chunk's approach requests could not be read: ") + e.what());
  }
  return out;
}

std::string encodeApproachAnswers(const std::vector<ApproachAnswer>& answers) {
  Json list = Json::array();
  for (const auto& a : answers) {
    Json results = Json::array();
    for (std::size_t i = 0; i < a.results.size(); ++i) {
      const ApproachResult& r = a.results[i];
      results.push_back({{"status", toString(r.status)},
                         {"path", Json::binary(doubles(r.path))},
                         {"retract", Json::binary(doubles(r.retract))},
                         {"length", r.length},
                         {"planner", r.planner},
                         {"reason", r.reason},
                         {"seconds", i < a.seconds.size() ? a.seconds[i] : 0.0}});
    }
    list.push_back(std::move(results));
  }
  return bytes(list);
}

std::vector<ApproachAnswer> decodeApproachAnswers(const std::string& data, std::size_t items) {
  const Json list = parsed(data, "approach results");
  if (!list.is_array() || list.size() != items)
    throw InputError("", "a distributed chunk's approach results are not one list per item asked for");
  std::vector<ApproachAnswer> out;
  try {
    for (const auto& item : list) {
      ApproachAnswer a;
      for (const auto& j : item) {
        ApproachResult r;
        r.status = statusOf(j.at("status").get<std::string>());
        r.path = points(j.at("path"), "path");
        r.retract = points(j.at("retract"), "retract");
        r.length = j.at("length").get<double>();
        r.planner = j.at("planner").get<std::string>();
        r.reason = j.at("reason").get<std::string>();
        a.results.push_back(std::move(r));
        a.seconds.push_back(j.at("seconds").get<double>());
      }
      out.push_back(std::move(a));
    }
  } catch (const Json::exception& e) {
    throw InputError("", std::string("a distributed chunk's approach results could not be read: ") + e.what());
  }
  return out;
}

std::vector<ApproachAnswer> answerApproaches(ApproachVerifier& verifier, const std::vector<std::vector<ApproachRequest>>& items,
                                             const Termination& stop) {
  std::vector<ApproachAnswer> out(items.size());
  for (std::size_t k = 0; k < items.size(); ++k) {
    if (stop()) throw InterruptedError("stopped while verifying approaches and transits");
    for (const auto& q : items[k]) {
      const auto t0 = std::chrono::steady_clock::now();
      out[k].results.push_back(verifier.verify(q, stop));
      out[k].seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      if (out[k].results.back().status != ApproachStatus::Verified) break;
    }
  }
  return out;
}

std::string approachChunk(ApproachVerifier& verifier, const Scene& scene, const Termination& stop, const std::string& payload) {
  return encodeApproachAnswers(answerApproaches(verifier, decodeApproachItems(payload, scene), stop));
}

std::vector<ApproachAnswer> dealtApproaches(Cluster& cluster, ApproachVerifier& verifier,
                                            const std::vector<std::vector<ApproachRequest>>& items, const std::string& what,
                                            const Termination& stop, ProgressReporter& progress) {
  std::vector<ApproachAnswer> out;
  if (items.empty()) return out;
  const Chunks chunks = chunksOf(items.size(), static_cast<std::size_t>(std::max(1, cluster.ranks())), 1);
  std::vector<std::string> payloads;
  for (std::size_t k = 0; k < chunks.counts.size(); ++k) {
    const auto first = items.begin() + static_cast<std::ptrdiff_t>(chunks.first(k));
    payloads.push_back(encodeApproachItems({first, first + static_cast<std::ptrdiff_t>(chunks.counts[k])}));
  }
  const Scene* scene = nullptr;
  for (const auto& item : items)
    if (!item.empty() && !scene) scene = item.front().scene;
  if (!scene) return std::vector<ApproachAnswer>(items.size());  // no request to answer
  out.reserve(items.size());
  cluster.deal(
      "approach", what + " (" + verifier.pluginName() + ")", std::string(), payloads, chunks.counts,
      [&](const std::string& payload) { return approachChunk(verifier, *scene, stop, payload); },
      [&](std::size_t k, const std::string& result) {
        for (auto& a : decodeApproachAnswers(result, chunks.counts[k])) {
          // An item is answered up to its first failure: every request, or a failing last one.
          const std::size_t asked = items[out.size()].size();
          bool whole = (asked == 0 || !a.results.empty()) && a.results.size() <= asked && a.seconds.size() == a.results.size();
          for (std::size_t i = 0; whole && i + 1 < a.results.size(); ++i) whole = a.results[i].status == ApproachStatus::Verified;
          if (whole && a.results.size() < asked) whole = a.results.back().status != ApproachStatus::Verified;
          if (!whole)
            throw InputError("", "a distributed chunk's approach results do not answer item " + std::to_string(out.size() + 1) + " of " +
                                     std::to_string(items.size()) + " (" + std::to_string(a.results.size()) + " results for " +
                                     std::to_string(asked) + " requests)");
          out.push_back(std::move(a));
        }
      },
      [&](std::size_t k) { return what + " " + chunks.range(k); }, stop, progress);
  return out;
}

TaskHandler calibrationTasks(const CalibrationProblem& given, const Termination& stop) {
  struct State {
    std::shared_ptr<VisibilityBackend> backend;
    VisibilityProblem visibility;
    Termination stop;
  };
  auto state = std::make_shared<State>(State{guarded(given.backend), visibilityProblem(given), stop});
  const auto& refs = given.registration.references;
  state->visibility.targets.insert(state->visibility.targets.end(), refs.begin(), refs.end());
  return [state](const std::string& task, const std::string&, const std::string& payload) -> std::string {
    if (task != "visibility") throw PluginError("a calibration run has no distributed task '" + task + "'");
    return visibilityChunk(*state->backend, state->visibility, state->stop, payload);
  };
}

std::string visibilityChunk(VisibilityBackend& backend, const VisibilityProblem& base, const Termination& stop,
                            const std::string& payload) {
  VisibilityProblem step = base;
  step.positions = decodePositions(payload);
  return encodeVisibilityRows(backend.compute(step, stop, NullProgress::instance()));
}

std::string encodeVisibilityRows(const VisibilityMatrix& matrix) {
  Json rows = Json::array();
  for (const auto& row : matrix.rows) rows.push_back(bitsOf(row));
  return bytes({{"targets", matrix.targets}, {"segments", matrix.segmentsTested}, {"rows", std::move(rows)}});
}

VisibilityMatrix decodeVisibilityRows(const std::string& data) {
  const Json j = parsed(data, "visibility rows");
  VisibilityMatrix m;
  try {
    m.targets = j.at("targets").get<std::size_t>();
    m.segmentsTested = j.at("segments").get<std::size_t>();
    for (const auto& r : j.at("rows")) m.rows.push_back(bitsetOf(r, m.targets, "visibility row"));
  } catch (const Json::exception& e) {
    throw InputError("", std::string("a distributed chunk's visibility rows could not be read: ") + e.what());
  }
  return m;
}

std::string encodePositions(const std::vector<Vec3>& positions) { return bytes(Json::binary(doubles(positions))); }

std::vector<Vec3> decodePositions(const std::string& data) { return points(parsed(data, "positions"), "positions"); }

Chunks chunksOf(std::size_t total, std::size_t ranks, std::size_t least) {
  Chunks out;
  out.total = total;
  ranks = std::max<std::size_t>(ranks, 1);
  out.size = std::max<std::size_t>({least, 1, (total + 8 * ranks - 1) / (8 * ranks)});
  for (std::size_t first = 0; first < total; first += out.size) out.counts.push_back(std::min(total, first + out.size) - first);
  return out;
}

std::string Chunks::range(std::size_t chunk) const {
  return std::to_string(first(chunk) + 1) + " to " + std::to_string(first(chunk) + counts[chunk]) + " of " +
         std::to_string(total) + " (chunk " + std::to_string(chunk + 1) + " of " + std::to_string(counts.size()) + ")";
}

PointChunks pointChunks(std::span<const Vec3> points, std::size_t ranks, std::size_t least) {
  PointChunks out;
  static_cast<Chunks&>(out) = chunksOf(points.size(), ranks, least);
  for (std::size_t k = 0; k < out.counts.size(); ++k) {
    const auto first = points.begin() + static_cast<std::ptrdiff_t>(out.first(k));
    out.payloads.push_back(encodePositions({first, first + static_cast<std::ptrdiff_t>(out.counts[k])}));
  }
  return out;
}

}  // namespace vantage::planning
