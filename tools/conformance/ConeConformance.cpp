// The cone suite: a cone representation's full and empty cones; cones made from cube-map bitmaps
// hold exactly the directions of their set pixels; the set algebra's laws (De Morgan,
// distributivity, absorption, complement, measure additivity, inclusion) hold direction by
// direction; samples lie inside; serialization round-trips and refuses garbage.
#include <random>

#include "Kit.h"
#include "vantage/Cone.h"
#include "vantage/CubeMap.h"

namespace vantage::kit {
namespace {

constexpr int kN = 16;

class ConeConformance : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { rep = make<ConeRepresentation>("cone", GetParam()); }
  CubeBitmap randomBits(std::uint32_t seed, double density) const {
    std::mt19937 rng(seed);
    CubeBitmap b(kN);
    for (std::size_t k = 0; k < b.size(); ++k)
      if ((rng() % 1000) < density * 1000) b.set(k);
    return b;
  }
  /// A cone of random pixels; none when the representation holds no cube-map cones.
  ConePtr random(std::uint32_t seed, double density) {
    try {
      return rep->fromCubeBitmap(randomBits(seed, density));
    } catch (const PluginError&) {
      return nullptr;
    }
  }
  std::shared_ptr<ConeRepresentation> rep;
};

TEST_P(ConeConformance, FullAndEmptyCones) {
  const auto full = rep->full(), empty = rep->empty();
  EXPECT_TRUE(full->isFull());
  EXPECT_FALSE(full->isEmpty());
  EXPECT_TRUE(empty->isEmpty());
  EXPECT_FALSE(empty->isFull());
  EXPECT_NEAR(full->solidAngle(), 4 * M_PI, 1e-9);
  EXPECT_NEAR(empty->solidAngle(), 0.0, 1e-12);
  for (const Vec3& d : sphereDirections(200)) {
    EXPECT_TRUE(full->contains(d));
    EXPECT_FALSE(empty->contains(d));
  }
  EXPECT_TRUE(empty->isSubsetOf(*full));
  EXPECT_FALSE(full->isSubsetOf(*empty));
  EXPECT_EQ(full->representation(), GetParam());
}

TEST_P(ConeConformance, ABitmapConeHoldsTheDirectionsOfItsPixels) {
  const CubeBitmap bits = randomBits(4, 0.4);
  ConePtr cone;
  try {
    cone = rep->fromCubeBitmap(bits);
  } catch (const PluginError& e) {
    GTEST_SKIP() << "holds no cube-map cones: " << e.what();
  }
  for (int f = 0; f < 6; ++f)
    for (int r = 0; r < kN; ++r)
      for (int c = 0; c < kN; ++c)
        ASSERT_EQ(cone->contains(cubemap::pixelCenter(f, r, c, kN)), bits.test(cubemap::bitIndex(f, r, c, kN)))
            << "pixel " << f << "/" << r << "/" << c;
  double area = 0;
  for (int f = 0; f < 6; ++f)
    for (int r = 0; r < kN; ++r)
      for (int c = 0; c < kN; ++c)
        if (bits.test(cubemap::bitIndex(f, r, c, kN))) area += cubemap::pixelSolidAngle(r, c, kN);
  EXPECT_NEAR(cone->solidAngle(), area, 1e-6);
}

TEST_P(ConeConformance, TheSetAlgebraHoldsDirectionByDirection) {
  for (std::uint32_t s = 0; s < 3; ++s) {
    const auto a = random(s, 0.5), b = random(s + 100, 0.3), c = random(s + 200, 0.7);
    if (!a) GTEST_SKIP() << "holds no cube-map cones (the suite builds its cones from bitmaps)";
    const auto deMorganL = a->unite(*b)->complement(), deMorganR = a->complement()->intersect(*b->complement());
    const auto distL = a->intersect(*b->unite(*c)), distR = a->intersect(*b)->unite(*a->intersect(*c));
    const auto absorb = a->unite(*a->intersect(*b));
    const auto notA = a->complement(), aAndB = a->intersect(*b), aOrB = a->unite(*b);
    for (const Vec3& d : sphereDirections(1500)) {
      ASSERT_EQ(deMorganL->contains(d), deMorganR->contains(d)) << "De Morgan at (" << d.transpose() << ")";
      ASSERT_EQ(distL->contains(d), distR->contains(d)) << "distributivity at (" << d.transpose() << ")";
      ASSERT_EQ(absorb->contains(d), a->contains(d)) << "absorption at (" << d.transpose() << ")";
      ASSERT_EQ(notA->contains(d), !a->contains(d)) << "complement at (" << d.transpose() << ")";
      ASSERT_EQ(aAndB->contains(d), a->contains(d) && b->contains(d));
      ASSERT_EQ(aOrB->contains(d), a->contains(d) || b->contains(d));
    }
    EXPECT_TRUE(a->intersect(*notA)->isEmpty());
    EXPECT_TRUE(a->unite(*notA)->isFull());
    EXPECT_NEAR(a->solidAngle() + notA->solidAngle(), 4 * M_PI, 1e-6);
    EXPECT_NEAR(aOrB->solidAngle() + aAndB->solidAngle(), a->solidAngle() + b->solidAngle(), 1e-6);
    EXPECT_TRUE(aAndB->isSubsetOf(*a));
    EXPECT_TRUE(a->isSubsetOf(*aOrB));
    EXPECT_FALSE(a->isSubsetOf(*aAndB)) << "a is no subset of a part of it";
  }
}

TEST_P(ConeConformance, SamplesLieInside) {
  const auto a = random(9, 0.2);
  if (!a) GTEST_SKIP() << "holds no cube-map cones";
  const auto samples = a->sample(60, 1);
  EXPECT_EQ(samples.size(), 60u);
  for (const auto& d : samples) {
    EXPECT_NEAR(d.norm(), 1.0, 1e-9);
    EXPECT_TRUE(a->contains(d)) << "(" << d.transpose() << ")";
  }
  EXPECT_TRUE(rep->empty()->sample(10, 0).empty());
}

TEST_P(ConeConformance, SerializationRoundTripsAndRefusesGarbage) {
  for (const ConePtr& a : {random(3, 0.4), rep->full(), rep->empty()}) {
    if (!a) continue;
    const auto back = rep->deserialize(a->serialize());
    ASSERT_TRUE(back);
    for (const Vec3& d : sphereDirections(500)) ASSERT_EQ(back->contains(d), a->contains(d)) << "(" << d.transpose() << ")";
  }
  EXPECT_THROW(rep->deserialize(nlohmann::json::object()), InputError);
  EXPECT_THROW(rep->deserialize(nlohmann::json::array({1, 2, 3})), InputError);
  EXPECT_THROW(rep->deserialize({{"representation", "no-such-representation"}}), InputError);
}

INSTANTIATE_TEST_SUITE_P(Plugin, ConeConformance, ::testing::ValuesIn(subjects("cone")), testName);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(ConeConformance);

}  // namespace
}  // namespace vantage::kit
