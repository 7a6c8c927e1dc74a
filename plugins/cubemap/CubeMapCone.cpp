// The `cubemap` cone representation: a bit per cube-map pixel (docs/design.md §4). Exact set
// algebra on the bitmap; solid angles from exact per-pixel solid angles.
#include <algorithm>
#include <cmath>

#include "vantage/Cone.h"
#include "vantage/Error.h"
#include "vantage/PluginLibrary.h"

namespace vantage::plugins {
namespace {

class CubeMapCone final : public DirectionCone {
 public:
  explicit CubeMapCone(CubeBitmap bits) : bits_(std::move(bits)) {}

  std::string representation() const override { return "cubemap"; }
  bool contains(const Vec3& d) const override {
    const auto p = cubemap::locate(d, bits_.resolution());
    return bits_.test(p.face, p.row, p.col);
  }
  double solidAngle() const override { return bits_.solidAngle(); }
  bool isEmpty() const override { return bits_.none(); }
  bool isFull() const override { return bits_.all(); }
  ConePtr complement() const override { return make(~bits_); }
  ConePtr intersect(const DirectionCone& other) const override { return make(bits_ & bitsOf(other)); }
  ConePtr unite(const DirectionCone& other) const override { return make(bits_ | bitsOf(other)); }
  bool isSubsetOf(const DirectionCone& other) const override { return bits_.isSubsetOf(bitsOf(other)); }

  std::vector<Vec3> sample(std::size_t count, std::uint64_t seed) const override {
    // Evenly strided over the set pixels in layout order, with a seed-dependent phase.
    std::vector<std::size_t> set;
    for (std::size_t k = 0; k < bits_.size(); ++k)
      if (bits_.test(k)) set.push_back(k);
    std::vector<Vec3> out;
    if (set.empty() || count == 0) return out;
    count = std::min(count, set.size());
    const double stride = static_cast<double>(set.size()) / static_cast<double>(count);
    const double phase = static_cast<double>(seed % 1000) / 1000.0;
    const int n = bits_.resolution();
    for (std::size_t i = 0; i < count; ++i) {
      const auto k = set[std::min(set.size() - 1, static_cast<std::size_t>((static_cast<double>(i) + phase) * stride))];
      const int face = static_cast<int>(k / (static_cast<std::size_t>(n) * n));
      const int row = static_cast<int>((k / n) % n);
      const int col = static_cast<int>(k % n);
      out.push_back(cubemap::pixelCenter(face, row, col, n));
    }
    return out;
  }

  nlohmann::json serialize() const override {
    return {{"representation", "cubemap"}, {"resolution", bits_.resolution()}, {"bits", bits_.toBase64()}};
  }

  CubeBitmap rasterize(int resolution) const override {
    if (resolution == bits_.resolution()) return bits_;
    CubeBitmap out(resolution);
    for (int f = 0; f < cubemap::kFaces; ++f)
      for (int r = 0; r < resolution; ++r)
        for (int c = 0; c < resolution; ++c)
          if (contains(cubemap::pixelCenter(f, r, c, resolution))) out.set(f, r, c);
    return out;
  }

  const CubeBitmap& bits() const { return bits_; }

 private:
  ConePtr make(CubeBitmap bits) const { return own(new CubeMapCone(std::move(bits))); }

  CubeBitmap bitsOf(const DirectionCone& other) const {
    if (auto* cube = dynamic_cast<const CubeMapCone*>(&other)) {
      if (cube->bits_.resolution() != bits_.resolution())
        throw PluginError("cubemap: cannot combine cones of resolution " + std::to_string(bits_.resolution()) +
                          " and " + std::to_string(cube->bits_.resolution()));
      return cube->bits_;
    }
    // Another representation: compare on this cone's pixel centres.
    return other.rasterize(bits_.resolution());
  }

  CubeBitmap bits_;
};

class CubeMapRepresentation final : public ConeRepresentation {
 public:
  explicit CubeMapRepresentation(int resolution) : resolution_(resolution) {}
  ConePtr full() const override { return own(new CubeMapCone(CubeBitmap(resolution_, true))); }
  ConePtr empty() const override { return own(new CubeMapCone(CubeBitmap(resolution_, false))); }
  ConePtr fromCubeBitmap(CubeBitmap bitmap) const override { return own(new CubeMapCone(std::move(bitmap))); }
  ConePtr deserialize(const nlohmann::json& json) const override {
    if (!json.is_object()) throw InputError("", "serialized cone: expected a JSON object");
    for (const auto& [key, value] : json.items())
      if (key != "representation" && key != "resolution" && key != "bits")
        throw InputError("", "serialized cone: unknown key '" + key + "'; expected representation, resolution, bits");
    if (!json.contains("representation") || !json["representation"].is_string() || json["representation"] != "cubemap")
      throw InputError("", "serialized cone: representation must be \"cubemap\"");
    if (!json.contains("resolution") || !json["resolution"].is_number_integer())
      throw InputError("", "serialized cone: 'resolution' must be an integer");
    const auto n = json["resolution"].get<std::int64_t>();
    if (n < cubemap::kMinResolution || n > cubemap::kMaxResolution)
      throw InputError("", "serialized cone: resolution " + std::to_string(n) + " is outside [1, 1024]");
    if (!json.contains("bits") || !json["bits"].is_string())
      throw InputError("", "serialized cone: 'bits' must be a base64 string");
    return own(new CubeMapCone(CubeBitmap::fromBase64(static_cast<int>(n), json["bits"].get<std::string>())));
  }

 private:
  int resolution_;
};

}  // namespace

VANTAGE_PLUGINS("cubemap",
    factoryOf<ConeRepresentation>(
        "cubemap", "1.0.0",
        "Direction cones as one bit per cube-map pixel (docs/design.md §4 layout); exact set algebra, "
        "exact per-pixel solid angles.",
        {ParamSpec::integer("resolution", 32, 1, 1024,
                            "pixels per cube face edge of full()/empty() cones; cones made from a "
                            "backend's bitmap keep the backend's resolution")},
        [](const ParamValues& p) { return new CubeMapRepresentation(static_cast<int>(p.getInt("resolution"))); }))

}  // namespace vantage::plugins
