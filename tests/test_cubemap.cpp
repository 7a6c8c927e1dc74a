// The cube-map contract of docs/design.md §4 and the `cubemap` cone representation's conformance.
#include <gtest/gtest.h>

#include <random>

#include "support/Fixtures.h"

using namespace vantage;
using namespace vantage::test;

namespace {

// docs/design.md §4 written out literally, independent of the framework's table.
Vec3 designDirection(int face, double s, double t) {
  const double sc = 2 * s - 1, tc = 2 * t - 1;
  switch (face) {
    case 0: return {1, -tc, -sc};
    case 1: return {-1, -tc, sc};
    case 2: return {sc, 1, tc};
    case 3: return {sc, -1, -tc};
    case 4: return {sc, -tc, 1};
    default: return {-sc, -tc, -1};
  }
}

TEST(CubeMapLayout, PixelCentresFollowTheContract) {
  for (int n : {1, 8, 33}) {
    double total = 0;
    for (int f = 0; f < 6; ++f)
      for (int r = 0; r < n; ++r)
        for (int c = 0; c < n; ++c) {
          const Vec3 d = cubemap::pixelCenter(f, r, c, n);
          const Vec3 expect = designDirection(f, (c + 0.5) / n, (r + 0.5) / n).normalized();
          EXPECT_LT((d - expect).norm(), 1e-12);
          const auto p = cubemap::locate(d, n);
          EXPECT_EQ(p.face, f);
          EXPECT_EQ(p.row, r);
          EXPECT_EQ(p.col, c);
          total += cubemap::pixelSolidAngle(r, c, n);
        }
    EXPECT_NEAR(total, 4 * M_PI, 1e-9) << n;
  }
}

TEST(CubeMapLayout, PixelSolidAngleMatchesNumericalIntegration) {
  const int n = 4;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      double sum = 0;
      const int k = 200;
      for (int i = 0; i < k; ++i)
        for (int j = 0; j < k; ++j) {
          const double x = 2 * (c + (j + 0.5) / k) / n - 1, y = 2 * (r + (i + 0.5) / k) / n - 1;
          sum += std::pow(1 + x * x + y * y, -1.5) * (2.0 / n / k) * (2.0 / n / k);
        }
      EXPECT_NEAR(cubemap::pixelSolidAngle(r, c, n), sum, 1e-6);
    }
}

TEST(CubeMapLayout, BitStreamIsFaceMajorLsbFirstBase64) {
  CubeBitmap b(2);
  b.set(0);  // face 0, row 0, col 0 -> bit 0 of byte 0
  b.set(9);  // bit 1 of byte 1
  b.set(cubemap::bitIndex(5, 1, 1, 2));  // the last bit, k = 23 -> bit 7 of byte 2
  const auto bytes = base64Decode(b.toBase64());
  ASSERT_EQ(bytes.size(), 3u);
  EXPECT_EQ(bytes[0], 0x01);
  EXPECT_EQ(bytes[1], 0x02);
  EXPECT_EQ(bytes[2], 0x80);
  EXPECT_EQ(CubeBitmap::fromBase64(2, b.toBase64()), b);
  EXPECT_THROW(CubeBitmap::fromBase64(2, "AQ=="), InputError);     // too short
  EXPECT_THROW(CubeBitmap::fromBase64(2, "A*EC"), InputError);     // bad character
  EXPECT_THROW(CubeBitmap::fromBase64(2, "AQI"), InputError);      // bad length
}

class CubeMapCone : public ::testing::Test {
 protected:
  std::shared_ptr<ConeRepresentation> rep = host().create<ConeRepresentation>("cone", "cubemap", {});
  ConePtr random(int n, std::uint32_t seed, double density) {
    std::mt19937 rng(seed);
    CubeBitmap b(n);
    for (std::size_t k = 0; k < b.size(); ++k)
      if ((rng() % 1000) < density * 1000) b.set(k);
    return rep->fromCubeBitmap(b);
  }
};

TEST_F(CubeMapCone, SetAlgebraLaws) {
  for (std::uint32_t s = 0; s < 5; ++s) {
    auto a = random(16, s, 0.5), b = random(16, s + 100, 0.3), c = random(16, s + 200, 0.7);
    // De Morgan, distributivity, absorption, complement, measure additivity.
    EXPECT_EQ(a->unite(*b)->complement()->rasterize(16), a->complement()->intersect(*b->complement())->rasterize(16));
    EXPECT_EQ(a->intersect(*b->unite(*c))->rasterize(16), a->intersect(*b)->unite(*a->intersect(*c))->rasterize(16));
    EXPECT_EQ(a->unite(*a->intersect(*b))->rasterize(16), a->rasterize(16));
    EXPECT_TRUE(a->intersect(*a->complement())->isEmpty());
    EXPECT_TRUE(a->unite(*a->complement())->isFull());
    EXPECT_NEAR(a->solidAngle() + a->complement()->solidAngle(), 4 * M_PI, 1e-9);
    EXPECT_NEAR(a->unite(*b)->solidAngle() + a->intersect(*b)->solidAngle(), a->solidAngle() + b->solidAngle(), 1e-9);
    EXPECT_TRUE(a->intersect(*b)->isSubsetOf(*a));
    EXPECT_TRUE(a->isSubsetOf(*a->unite(*b)));
  }
}

TEST_F(CubeMapCone, SerializationRoundTripsAndRejectsGarbage) {
  auto a = random(32, 3, 0.4);
  const auto j = a->serialize();
  EXPECT_EQ(j["representation"], "cubemap");
  EXPECT_EQ(j["resolution"], 32);
  EXPECT_EQ(rep->deserialize(j)->rasterize(32), a->rasterize(32));
  EXPECT_THROW(rep->deserialize({{"representation", "cubemap"}, {"resolution", 32}}), InputError);
  EXPECT_THROW(rep->deserialize({{"representation", "cubemap"}, {"resolution", 0}, {"bits", ""}}), InputError);
  EXPECT_THROW(rep->deserialize({{"representation", "other"}, {"resolution", 2}, {"bits", ""}}), InputError);
  EXPECT_THROW(rep->deserialize({{"representation", "cubemap"}, {"resolution", 2}, {"bits", "AAAA"}, {"x", 1}}), InputError);
}

TEST_F(CubeMapCone, SamplesLieInsideAndContainsMatchesPixels) {
  auto a = random(16, 9, 0.2);
  for (const auto& d : a->sample(50, 1)) EXPECT_TRUE(a->contains(d));
  EXPECT_EQ(a->sample(10, 0).size(), 10u);
  EXPECT_TRUE(rep->empty()->sample(10, 0).empty());
  // Rasterizing at a finer resolution keeps every fine pixel whose centre is in a set coarse pixel.
  const auto fine = a->rasterize(32);
  for (int f = 0; f < 6; ++f)
    for (int r = 0; r < 32; ++r)
      for (int c = 0; c < 32; ++c) EXPECT_EQ(fine.test(f, r, c), a->contains(cubemap::pixelCenter(f, r, c, 32)));
}

TEST_F(CubeMapCone, DifferentResolutionsDoNotMixSilently) {
  EXPECT_THROW(random(16, 1, 0.5)->intersect(*random(32, 1, 0.5)), PluginError);
}

}  // namespace
