// The kit's host, its subjects and its geometric references (Kit.h).
#include "Kit.h"

#include <algorithm>
#include <limits>
#include <map>

namespace vantage::kit {

PluginHost& host() {
  static PluginHost h;
  return h;
}

namespace {
std::map<std::string, std::vector<std::string>>& subjectMap() {
  static std::map<std::string, std::vector<std::string>> m;
  return m;
}
}  // namespace

const std::vector<std::string>& subjects(const std::string& kind) { return subjectMap()[kind]; }

void addSubject(const std::string& kind, const std::string& name) { subjectMap()[kind].push_back(name); }

bool has(const std::string& kind, const std::string& name) {
  const auto names = host().available(kind);
  return std::find(names.begin(), names.end(), name) != names.end();
}

std::string testName(const ::testing::TestParamInfo<std::string>& info) {
  std::string s = info.param;
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return s;
}

Scene cell(bool withObstacles) {
  Scene s;
  s.bodies.push_back(boxBody("plate", BodyRole::Workpiece, Vec3(-50, -50, -10), Vec3(50, 50, 0)));
  if (withObstacles) {
    s.bodies.push_back(boxBody("wall", BodyRole::Fixture, Vec3(10, -50, 0), Vec3(12, 50, 20)));
    s.bodies.push_back(boxBody("bridge", BodyRole::Obstacle, Vec3(-30, -20, 15), Vec3(-10, 20, 18)));
  }
  return s;
}

std::optional<bool> clearly(const std::function<bool(const Vec3&)>& blocked, const Vec3& d, double angle) {
  const bool answer = blocked(d);
  const Mat3 f = frameAlong(d);
  // Five rings of twelve: a band of free directions thinner than the disc (a slot between two
  // bodies) shows in some ring.
  for (const double a : {angle / 8, angle / 4, angle / 2, 3 * angle / 4, angle})
    for (int k = 0; k < 12; ++k) {
      const double phi = k * M_PI / 6 + a;
      const Vec3 e = f * Vec3(std::sin(a) * std::cos(phi), std::sin(a) * std::sin(phi), std::cos(a));
      if (blocked(e) != answer) return std::nullopt;
    }
  return answer;
}

std::vector<Vec3> sphereDirections(std::size_t count) {
  std::vector<Vec3> out;
  // Turned off the axes and the coordinate planes, where pixel and face boundaries lie (a closed
  // cone and its closed complement both hold their common boundary).
  const Mat3 turn = Eigen::AngleAxisd(0.3141, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (std::size_t i = 0; i < count; ++i) {
    const double z = 1.0 - 2.0 * (static_cast<double>(i) + 0.5) / static_cast<double>(count);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z)), phi = golden * static_cast<double>(i);
    out.push_back(turn * Vec3(r * std::cos(phi), r * std::sin(phi), z));
  }
  return out;
}

Mat3 frameAlong(const Vec3& d) {
  const Vec3 z = d.normalized();
  const Vec3 helper = std::abs(z.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 x = helper.cross(z).normalized(), y = z.cross(x);
  Mat3 r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  return r;
}

}  // namespace vantage::kit
