// libFuzzer target: a cone representation's decoder (the `gac` field of a report), chosen at
// build time by VANTAGE_FUZZ_CONE (cubemap, spherical-polygon). Bytes that are not JSON are
// skipped (the JSON library's own parser is not ours to fuzz); JSON the decoder does not accept
// must give a vantage::Error. A cone it accepts must behave as a set: a solid angle in [0, 4π],
// a serialization that reads back to the same set, a complement that is disjoint from it and
// fills the sphere with it.
// Read back, a serialization gives the same set up to the rounding of its doubles (1e-9 sr).
#include <cmath>
#include <nlohmann/json.hpp>

#include "FuzzSupport.h"
#include "vantage/Cone.h"
#include "vantage/Error.h"

using namespace vantage;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static auto rep = fuzz::host().create<ConeRepresentation>(
      "cone", VANTAGE_FUZZ_CONE, ParamValues::defaults(fuzz::host().factory("cone", VANTAGE_FUZZ_CONE).parameters));
  const nlohmann::json json = nlohmann::json::parse(data, data + size, nullptr, /*allow_exceptions=*/false);
  if (json.is_discarded()) return 0;
  ConePtr cone;
  try {
    cone = rep->deserialize(json);
  } catch (const Error&) {
    return 0;
  }
  if (!cone) fuzz::fail("deserialize returned no cone");
  const double omega = cone->solidAngle();
  if (!(omega >= -1e-9 && omega <= 4 * M_PI + 1e-9)) fuzz::fail("solid angle outside [0, 4 pi]");
  // Serialized vertices are doubles: read back, the set may differ by rounding, no more.
  const ConePtr again = rep->deserialize(cone->serialize());
  const ConePtr rest = cone->complement();
  if (again->intersect(*rest)->solidAngle() > 1e-9 || cone->intersect(*again->complement())->solidAngle() > 1e-9)
    fuzz::fail("serialization does not read back to the same set");
  if (!cone->intersect(*rest)->isEmpty()) fuzz::fail("a cone meets its complement");
  if (!cone->unite(*rest)->isFull()) fuzz::fail("a cone and its complement do not fill the sphere");
  for (const Vec3& d : cone->sample(4, 1))
    if (!d.allFinite() || std::abs(d.norm() - 1) > 1e-9) fuzz::fail("a sampled direction is not a unit vector");
  (void)cone->rasterize(4);
  return 0;
}
