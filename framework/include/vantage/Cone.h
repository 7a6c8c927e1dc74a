#pragma once
// Direction cones: subsets of the unit sphere S². A ConeRepresentation plugin creates cones of
// one kind; cones of the same representation combine with each other.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vantage/CubeMap.h"
#include "vantage/Plugin.h"

namespace vantage {

class DirectionCone;
using ConePtr = std::shared_ptr<const DirectionCone>;

class DirectionCone : public Object {
 public:
  ~DirectionCone() override;
  virtual std::string representation() const = 0;
  /// Membership of a unit direction.
  virtual bool contains(const Vec3& direction) const = 0;
  /// Solid angle in steradians (4π for the full sphere).
  virtual double solidAngle() const = 0;
  virtual bool isEmpty() const = 0;
  virtual bool isFull() const = 0;
  virtual ConePtr complement() const = 0;
  /// Throws PluginError when the other cone is of an incompatible representation.
  virtual ConePtr intersect(const DirectionCone& other) const = 0;
  virtual ConePtr unite(const DirectionCone& other) const = 0;
  virtual bool isSubsetOf(const DirectionCone& other) const = 0;
  /// Up to count unit directions inside the cone, spread over it, deterministic for a seed.
  virtual std::vector<Vec3> sample(std::size_t count, std::uint64_t seed) const = 0;
  /// The report form (docs/design.md §4 for cube maps).
  virtual nlohmann::json serialize() const = 0;
  /// Centre-sampled cube map of any resolution, for comparisons and images.
  virtual CubeBitmap rasterize(int resolution) const = 0;
};

class ConeRepresentation : public Plugin {
 public:
  static constexpr const char* kInterfaceId = "vantage.ConeRepresentation/1";
  static constexpr const char* kKind = "cone";  ///< what configs and manifests call the kind
  ~ConeRepresentation() override;
  virtual ConePtr full() const = 0;
  virtual ConePtr empty() const = 0;
  /// A cone from a discrete backend's bitmap. Throws PluginError if this representation cannot
  /// hold cube-map cones of that resolution.
  virtual ConePtr fromCubeBitmap(CubeBitmap bitmap) const = 0;
  /// Inverse of DirectionCone::serialize; throws InputError on malformed input.
  virtual ConePtr deserialize(const nlohmann::json& json) const = 0;
};

/// A cone whose report form (DirectionCone::serialize) rounds may give its exact form too, so
/// that a cone moved between the processes of one run (vantage/planning/Distribution.h)
/// arrives as it left; its representation then reads it (ExactConeReader). Found by
/// dynamic_cast: a representation without it travels in its report form.
class ExactConeForm {
 public:
  virtual ~ExactConeForm();
  virtual std::string exactForm() const = 0;
};

class ExactConeReader {
 public:
  virtual ~ExactConeReader();
  /// The cone of `exact` (an exactForm()); `serialized`, the cone's serialize() as it was,
  /// is what the cone serializes to again. Throws InputError on malformed input.
  virtual ConePtr fromExactForm(const std::string& exact, const nlohmann::json& serialized) const = 0;
};

}  // namespace vantage
