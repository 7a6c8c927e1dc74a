#pragma once
// Probe models turn features into accessibility results using a backend, and describe their
// collision geometry for approach planning.
#include <span>
#include <string>
#include <vector>

#include <boost/dynamic_bitset.hpp>
#include <nlohmann/json.hpp>

#include "vantage/Accessibility.h"
#include "vantage/Error.h"
#include "vantage/Feature.h"

namespace vantage {

/// A solid primitive of the probe assembly, in the probe frame: the tip-ball centre at the
/// origin, the stylus along +z (towards the ram, i.e. the tip direction v1 maps to +z). The
/// frame is placed in the world by the shortest rotation that turns +z onto v1 (Eigen's
/// Quaternion::FromTwoVectors(v1, +z), inverted); the conformance kit places geometry() so.
struct ProbePrimitive {
  enum class Shape { Sphere, Capsule };
  Shape shape = Shape::Capsule;
  std::string part;  ///< "ball", "stylus", "extension", "head", "ram"
  Vec3 from = Vec3::Zero();
  Vec3 to = Vec3::Zero();  ///< capsule only
  double radius = 0.0;
};

/// A state of the probe: the ram (setup) direction v2 and the tip direction v1, unit vectors
/// pointing from the tip towards the ram. A straight probe has v1 == v2.
struct ProbeState {
  Vec3 setupDirection = Vec3::UnitZ();
  Vec3 tipDirection = Vec3::UnitZ();
  bool indexed = false;  ///< an articulating head's lattice orientation: headA/headB are meaningful
  double headA = 0.0;    ///< articulating heads: A (tilt from the ram axis) and B (about it), degrees
  double headB = 0.0;
};

struct FeatureAccessibility {
  ConePtr gac;   ///< directions from which every point of the feature is accessible
  ConePtr wgac;  ///< directions from which some point is accessible
  std::vector<ConePtr> pointCones;
  std::vector<Vec3> points;   ///< the tip-centre points the cones belong to (offset applied)
  /// Bent probes: D1, the tip directions v1 for which the tip segment (0, d) is free at every
  /// point (gac is then D2, the ram directions), and the D1 directions D2 was computed from.
  ConePtr tipCone;
  std::vector<Vec3> tipSamples;
  nlohmann::json extra = nlohmann::json::object();  ///< probe-specific report fields
};

struct ProbeContext {
  const Scene& scene;
  AccessibilityBackend& backend;
  const ConeRepresentation& cones;
  const Termination& stop;
  ProgressReporter& progress;
};

/// The backend's cones of many points, asked for `batch` points at a time; checks that it
/// returns one cone per point as checkCones() (vantage/Guard.h) wants it (PluginError naming the
/// backend otherwise).
std::vector<ConePtr> pointConesInBatches(const ProbeContext& context, std::span<const Vec3> points,
                                         const Segment& segment, std::size_t batch);

class ProbeModel : public Plugin {
 public:
  static constexpr const char* kInterfaceId = "vantage.ProbeModel/2";
  static constexpr const char* kKind = "probe";  ///< what configs and manifests call the kind
  ~ProbeModel() override;
  /// The segment every tip-centre point is tested with.
  virtual Segment segment() const = 0;
  /// Accessibility of many features at once (the backend is called in batches).
  virtual std::vector<FeatureAccessibility> analyse(const ProbeContext& context,
                                                    std::span<const Feature> features) = 0;
  /// Collision geometry of the whole assembly in a state, in the probe frame (see ProbePrimitive).
  virtual std::vector<ProbePrimitive> geometry(const ProbeState& state) const = 0;
  /// Echo of the probe's configuration for reports.
  virtual nlohmann::json describe() const = 0;

  // Bent probes (tip direction v1 may differ from the ram direction v2). The inspection job
  // then takes gac as D2, plans setups v2 from it, and asks for the states usable in each setup.
  virtual bool bent() const { return false; }
  /// d: the length of the tip segment from the tip centre to the joint.
  virtual double tipLength() const { return 0.0; }
  /// The orientations the probe may take with ram direction v2 (an articulating head's lattice;
  /// a free bent probe's direction lattice and the features' D1 samples).
  virtual std::vector<ProbeState> states(const Vec3& setupDirection, std::span<const FeatureAccessibility> results) const {
    (void)setupDirection;
    (void)results;
    return {};
  }
  /// For ram direction v2: per feature, which of `states` are collision-free at every point of
  /// it (v1 in D1 and the ram past the obstacles). One bitset of states.size() per feature.
  virtual std::vector<boost::dynamic_bitset<>> usableStates(const ProbeContext& context,
                                                            std::span<const FeatureAccessibility> results,
                                                            const Vec3& setupDirection,
                                                            std::span<const ProbeState> states) {
    (void)context;
    (void)setupDirection;
    (void)states;
    return std::vector<boost::dynamic_bitset<>>(results.size());
  }
  /// usableStates for many setups at once (states[s] for setups[s]); probes may spread the setups
  /// over threads. The result is the same as one call per setup, in order.
  virtual std::vector<std::vector<boost::dynamic_bitset<>>> usableStatesBatch(
      const ProbeContext& context, std::span<const FeatureAccessibility> results, std::span<const Vec3> setups,
      const std::vector<std::vector<ProbeState>>& states) {
    std::vector<std::vector<boost::dynamic_bitset<>>> out;
    for (std::size_t s = 0; s < setups.size(); ++s) {
      if (context.stop()) throw InterruptedError("stopped while testing probe states");
      out.push_back(usableStates(context, results, setups[s], states[s]));
      context.progress.advance(s + 1);
    }
    return out;
  }
  /// D1': the tip directions of D1 usable with ram direction v2 (null for straight probes).
  virtual ConePtr tipConeForSetup(const ProbeContext& context, const FeatureAccessibility& result,
                                  const Vec3& setupDirection) {
    (void)context;
    (void)result;
    (void)setupDirection;
    return nullptr;
  }
};

}  // namespace vantage
