// The `dmis` exporter: its programs read back by a small reader of the statements it emits,
// written here, and checked against the report they came from: every PIP point measured once,
// in order, with the approach path and retract the report gives, the sensor's angles on the
// machine those of the PIP's tip direction turned as the part lies, and setup rotations that
// mean one turn whichever way a reader composes them and turn each setup direction up the ram;
// replayed move by move against the part; and two programs compared with ones worked out by hand
// (a tilted block, a bore).
#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <iomanip>
#include <map>
#include <optional>

#include "Job.h"
#include "support/Fixtures.h"
#include "support/Reference.h"
#include "support/Run.h"
#include "support/TempConfig.h"

using namespace vantage;
using namespace vantage::test;

namespace {

/// One DMIS statement: `S(label)=MAJOR/args` or `MAJOR/args`.
struct Statement {
  std::string kind, label, major;
  std::vector<std::string> args;
  int line = 0;
};

/// Reads the statements of a DMIS program: `$$` comments dropped, lines ending in '$' joined
/// with the next, arguments split at commas outside quotes.
std::vector<Statement> readDmis(const std::string& program) {
  std::vector<Statement> out;
  std::istringstream in(program);
  std::string line, pending;
  int number = 0, first = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.rfind("$$", 0) == 0) continue;
    if (pending.empty()) first = number;
    if (!line.empty() && line.back() == '$') {
      pending += line.substr(0, line.size() - 1);
      continue;
    }
    std::string text = pending + line;
    pending.clear();
    if (text.empty()) continue;
    Statement s;
    s.line = first;
    const auto eq = text.find(")=");
    const auto slash = text.find('/');
    if (eq != std::string::npos && (slash == std::string::npos || eq < slash)) {
      const auto open = text.find('(');
      s.kind = text.substr(0, open);
      s.label = text.substr(open + 1, eq - open - 1);
      text = text.substr(eq + 2);
    }
    const auto sl = text.find('/');
    s.major = text.substr(0, sl);
    if (sl != std::string::npos) {
      std::string arg;
      bool quoted = false;
      for (char c : text.substr(sl + 1)) {
        if (c == '\'') quoted = !quoted;
        if (c == ',' && !quoted) {
          s.args.push_back(arg);
          arg.clear();
        } else {
          arg += c;
        }
      }
      s.args.push_back(arg);
    }
    out.push_back(s);
  }
  EXPECT_TRUE(pending.empty()) << "the program ends inside a continued statement";
  return out;
}

double number(const Statement& s, std::size_t i) {
  EXPECT_LT(i, s.args.size()) << s.major << " at line " << s.line;
  return i < s.args.size() ? std::stod(s.args[i]) : NAN;
}
Vec3 vec3(const Statement& s, std::size_t i) { return {number(s, i), number(s, i + 1), number(s, i + 2)}; }
Vec3 vec3(const json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

/// The machine's tip direction of an index head at (A, B) in degrees (SNSDEF/PROBE,INDEX,POL):
/// A from the ram's +Z, B about it from the machine's +X toward +Y (docs/plugins.md, `dmis`).
Vec3 polarTip(double aDeg, double bDeg) {
  const double a = aDeg * M_PI / 180, b = bDeg * M_PI / 180;
  return {std::sin(a) * std::cos(b), std::sin(a) * std::sin(b), std::cos(a)};
}

/// A turn about the machine's X, Y or Z axis (`axis` 'X', 'Y', 'Z') by degrees.
Eigen::Matrix3d turnAbout(char axis, double deg) {
  return Eigen::AngleAxisd(deg * M_PI / 180, axis == 'X' ? Vec3::UnitX() : axis == 'Y' ? Vec3::UnitY() : Vec3::UnitZ()).toRotationMatrix();
}

/// A setup's ROTATE statements read both ways DMIS readers might: each about the axes of the
/// system before it (the product in order) or about the machine's (in reverse order).
struct Turns {
  std::vector<std::pair<char, double>> steps;
  Eigen::Matrix3d inOrder() const {
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    for (const auto& [axis, deg] : steps) r = r * turnAbout(axis, deg);
    return r;
  }
  Eigen::Matrix3d reversed() const {
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    for (const auto& [axis, deg] : steps) r = turnAbout(axis, deg) * r;
    return r;
  }
};

/// The orientation docs/plugins.md gives a setup of direction u whose program has no ROTATEs
/// (aligned by datums): Rz(phi) Rx(theta) Rz(phi), phi = atan2(ux, uy), theta = u's angle from +Z.
Eigen::Matrix3d documentedTurn(const Vec3& u) {
  const double across = std::hypot(u.x(), u.y());
  const double phi = across > 1e-12 ? std::atan2(u.x(), u.y()) * 180 / M_PI : 0.0, theta = std::atan2(across, u.z()) * 180 / M_PI;
  return turnAbout('Z', phi) * turnAbout('X', theta) * turnAbout('Z', phi);
}

struct Measured {
  int setup;
  std::string sensor;
  Vec3 point, vector;
  std::optional<Vec3> from;  ///< where the last GOTO put the ball
  std::string label;
};
// Alignment by datums, per setup: the planes probed by hand, the datums defined on them, the
// datum system set, turned and moved; the features constructed from measured points.
struct DatumPlane {
  Vec3 nominal, vector;
  std::vector<Vec3> hits;
};
struct Alignment {
  std::vector<std::pair<std::string, std::vector<std::string>>> datset;  // datum label, its DIR/ORIG words
  std::optional<int> turnedAbout;
  std::optional<Vec3> moved;
  bool recalled = false;
};
struct Construction {
  int setup;
  std::string kind;
  Vec3 vector;
  std::vector<std::string> points;
};

/// The datum alignment of one setup against the report: the planes probed by hand at the datums'
/// points, defined as the datums in order, and the datum system the program sets, turns and
/// moves recovering part coordinates: a part placed anywhere on the machine (a rigid motion),
/// its datum planes measured there, gives back every planned point's nominal.
void checkDatumAlignment(const json& alignment, const json& pips, const Alignment& a, const std::map<std::string, std::string>& datumFeature,
                         const std::map<std::string, DatumPlane>& datumPlanes, int setup) {
  SCOPED_TRACE("setup " + std::to_string(setup + 1));
  const json& datums = alignment.at("datums");
  ASSERT_EQ(datums.size(), 3u);
  ASSERT_EQ(a.datset.size(), 3u) << "DATSET of three datums";
  ASSERT_TRUE(a.moved) << "no TRANS to the part's origin";
  const Eigen::Isometry3d placed = Eigen::Translation3d(123.4, -45.6, 678.9) * Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized());
  Eigen::Matrix3d axes = Eigen::Matrix3d::Zero();  // columns: the datum system's axes on the machine
  Eigen::Matrix3d normals;
  Vec3 offsets;
  std::array<int, 2> axisOf{};
  for (std::size_t i = 0; i < 3; ++i) {
    const json& d = datums[i];
    const std::string label = d.at("label");
    EXPECT_EQ(a.datset[i].first, label);
    ASSERT_TRUE(datumFeature.count(label)) << "datum " << label << " not defined";
    const DatumPlane& plane = datumPlanes.at(datumFeature.at(label));
    const int axis = d.at("axis").get<std::string>()[0] - 'x';
    Vec3 normal = Vec3::Zero();
    normal[axis] = d.at("sense").get<int>();
    EXPECT_LT((plane.vector - normal).norm(), 1e-9) << "datum " << label;
    const json& pip = pips.at(d.at("pip").get<std::size_t>() - 1);
    EXPECT_EQ(pip.at("feature"), d.at("feature"));
    ASSERT_EQ(plane.hits.size(), 3u);
    for (std::size_t k = 0; k < 3; ++k)
      EXPECT_LT((plane.hits[k] - vec3(pip.at("probing").at(d.at("points")[k].get<std::size_t>()).at("surface"))).norm(), 1e-4);
    const std::string letter(1, static_cast<char>('X' + axis));
    const std::vector<std::string> words =
        i < 2 ? std::vector<std::string>{letter + "DIR", letter + "ORIG"} : std::vector<std::string>{letter + "ORIG"};
    EXPECT_EQ(a.datset[i].second, words) << "datum " << label;
    // The plane as the CMM measures it on the placed part: through its three hits.
    const Vec3 h0 = placed * plane.hits[0], h1 = placed * plane.hits[1], h2 = placed * plane.hits[2];
    Vec3 n = (h1 - h0).cross(h2 - h0).normalized();
    if (n.dot(placed.linear() * plane.vector) < 0) n = -n;
    normals.row(static_cast<Eigen::Index>(i)) = n.transpose();
    offsets[static_cast<Eigen::Index>(i)] = n.dot(h0);
    if (i == 0) axes.col(axis) = n;
    if (i == 1) axes.col(axis) = (n - n.dot(axes.col(axisOf[0])) * axes.col(axisOf[0])).normalized();
    if (i < 2) axisOf[i] = axis;
  }
  const int third = 3 - axisOf[0] - axisOf[1];
  axes.col(third) = axes.col((third + 1) % 3).cross(axes.col((third + 2) % 3));
  Vec3 origin = normals.colPivHouseholderQr().solve(offsets);  // on all three planes
  if (a.turnedAbout) {
    axes.col((*a.turnedAbout + 1) % 3) *= -1;
    axes.col((*a.turnedAbout + 2) % 3) *= -1;
  }
  origin += axes * *a.moved;
  // Every point the setup measures, seen in the program's frame, is its nominal.
  std::size_t checked = 0;
  for (const auto& pip : pips) {
    if (pip.at("setup").get<int>() != setup + 1) continue;
    for (const auto& move : pip.at("probing")) {
      const Vec3 q = vec3(move.at("surface"));
      EXPECT_LT((axes.transpose() * (placed * q - origin) - q).norm(), 1e-3) << pip.at("feature");
      ++checked;
    }
  }
  EXPECT_GT(checked, 0u);
}

/// The planes, circles and cylinders constructed from measured points: each of one feature's
/// points in one setup, all of them, for every plane feature with three points or more and
/// every cylinder of half a turn or more with six points or more; none for the others.
void checkConstructions(const json& report, const std::map<std::string, std::pair<int, std::string>>& pointOf,
                        const std::map<std::string, Construction>& constructions) {
  std::map<std::pair<int, std::string>, std::set<std::string>> labels;  // (setup, feature) -> its point labels
  for (const auto& [label, where] : pointOf) labels[where].insert(label);
  std::set<std::pair<int, std::string>> built;
  for (const auto& [label, c] : constructions) {
    ASSERT_FALSE(c.points.empty());
    const auto where = pointOf.at(c.points.front());
    EXPECT_EQ(where.first, c.setup) << label;
    EXPECT_EQ(std::set<std::string>(c.points.begin(), c.points.end()), labels[where]) << label << ": not every point of " << where.second;
    EXPECT_TRUE(built.insert(where).second) << where.second << " constructed twice in one setup";
    for (const auto& f : report.at("features")) {
      if (f.at("name") != where.second) continue;
      ASSERT_TRUE(f.contains("geometry")) << label << " constructed from a face with no geometry";
      const json& g = f["geometry"];
      if (g.at("type") == "plane") {
        EXPECT_EQ(c.kind, "PLANE");
        EXPECT_LT((c.vector - vec3(g.at("normal"))).norm(), 1e-4);
      } else {
        EXPECT_TRUE(c.kind == "CIRCLE" || c.kind == "CYLNDR") << c.kind;
        EXPECT_GT(std::abs(c.vector.dot(vec3(g.at("axis")))), 1 - 1e-6);
      }
    }
  }
  for (const auto& [where, points] : labels) {
    for (const auto& f : report.at("features")) {
      if (f.at("name") != where.second || !f.contains("geometry")) continue;
      const json& g = f["geometry"];
      const bool expected = g.at("type") == "plane" ? points.size() >= 3 : g.at("arc_deg").get<double>() >= 180 && points.size() >= 6;
      EXPECT_EQ(built.count(where) > 0, expected) << where.second << " in setup " << where.first + 1;
    }
  }
}

/// Checks a program against its report. Coordinates are written with four decimals.
void checkAgainstReport(const std::string& program, const json& report) {
  const auto st = readDmis(program);
  ASSERT_GE(st.size(), 6u);
  EXPECT_EQ(st.front().major, "DMISMN");
  EXPECT_EQ(st.back().major, "ENDFIL");
  const std::set<std::string> emitted = {"DMISMN", "UNITS", "MODE",  "SNSET",  "SNSDEF", "TEXT",  "ROTATE", "SNSLCT", "FEAT",  "MEAS",
                                         "GOTO",   "PTMEAS", "ENDMES", "ENDFIL", "DATDEF", "DATSET", "TRANS", "RECALL", "CONST"};
  std::map<std::string, Vec3> sensors;  // label -> (A, B, is-index)
  double ballRadius = -1;  // from the sensors' ball diameters (one probe: all equal)
  std::map<std::string, Vec3> featurePoint;
  std::map<int, Turns> rotations;  // setup -> its ROTATE statements
  std::string sensor;
  int setup = -1;
  std::map<std::string, DatumPlane> datumPlanes;    // feature label -> plane
  std::map<std::string, std::string> datumFeature;  // datum label -> feature label
  std::map<int, Alignment> alignments;
  std::map<std::string, Construction> constructions;  // label -> construction
  std::map<std::string, std::pair<std::string, Vec3>> nominalOf;  // geometric feature label -> (kind, vector)
  bool manual = false;
  std::optional<std::string> openDatum;
  std::vector<Measured> measured;
  std::optional<Measured> open;
  std::optional<Vec3> at;
  bool afterPtmeas = false;
  for (const auto& s : st) {
    EXPECT_TRUE(emitted.count(s.major)) << s.major << " at line " << s.line;
    if (s.major == "MODE") manual = s.args.size() == 1 && s.args[0] == "MAN";
    if (s.major == "TEXT" && s.args.size() == 2 && s.args[1].rfind("'SETUP ", 0) == 0) {
      setup = std::stoi(s.args[1].substr(7)) - 1;  // 'SETUP n: ...'
      at.reset();  // the operator turns the part
    }
    if (s.major == "DATDEF") {
      ASSERT_EQ(s.args.size(), 2u);
      const std::string f = s.args[0].substr(3, s.args[0].size() - 4), d = s.args[1].substr(4, s.args[1].size() - 5);
      EXPECT_TRUE(datumPlanes.count(f)) << "DATDEF of a plane not measured, line " << s.line;
      EXPECT_TRUE(datumFeature.emplace(d, f).second) << "datum " << d << " defined twice";
    }
    if (s.major == "DATSET") {
      Alignment& a = alignments[setup];
      for (const auto& arg : s.args) {
        if (arg.rfind("DAT(", 0) == 0) a.datset.push_back({arg.substr(4, arg.size() - 5), {}});
        else if (!a.datset.empty()) a.datset.back().second.push_back(arg);
      }
    }
    if (s.major == "TRANS") {
      ASSERT_EQ(s.args.size(), 6u);
      EXPECT_EQ(s.args[0] + s.args[2] + s.args[4], "XORIGYORIGZORIG");
      alignments[setup].moved = Vec3(number(s, 1), number(s, 3), number(s, 5));
    }
    if (s.major == "RECALL") {
      EXPECT_EQ(s.args.at(0), "D(SETUP" + std::to_string(setup + 1) + ")");
      EXPECT_TRUE(alignments[setup].moved) << "RECALL of an alignment not defined, line " << s.line;
      alignments[setup].recalled = true;
    }
    if (s.major == "CONST") {
      ASSERT_GE(s.args.size(), 4u);
      const std::string f = s.args[1].substr(2, s.args[1].size() - 3);
      EXPECT_EQ(s.args[2], "BF");
      ASSERT_TRUE(nominalOf.count(f)) << "CONST of an undefined feature " << f;
      EXPECT_EQ(nominalOf[f].first, s.args[0]);
      Construction c{setup, s.args[0], nominalOf[f].second, {}};
      for (std::size_t i = 3; i < s.args.size(); ++i) c.points.push_back(s.args[i].substr(3, s.args[i].size() - 4));
      constructions[f] = c;
    }
    if (s.major == "UNITS") {
      EXPECT_EQ(s.args.at(0), report.at("units") == "mm" ? "MM" : "?");
    }
    if (s.major == "SNSDEF") {
      ASSERT_EQ(s.kind, "S");
      const double r = number(s, s.args.size() - 1) / 2;
      if (ballRadius >= 0) {
        EXPECT_NEAR(r, ballRadius, 1e-9) << "sensors of one probe with different balls";
      }
      ballRadius = r;
      ASSERT_GE(s.args.size(), 3u);
      if (s.args[1] == "INDEX") {
        EXPECT_EQ(s.args[2], "POL");
        sensors[s.label] = Vec3(number(s, 3), number(s, 4), 1);
      } else {
        EXPECT_EQ(s.args[1], "FIXED");
        sensors[s.label] = Vec3(0, 0, 0);
      }
    }
    if (s.major == "ROTATE" && s.label.rfind("SETUP", 0) != 0) {  // the datum system turned half a turn
      EXPECT_EQ(number(s, 1), 180);
      alignments[setup].turnedAbout = s.args.at(0)[0] - 'X';
      continue;
    }
    if (s.major == "ROTATE") {
      ASSERT_EQ(s.kind, "D");
      ASSERT_EQ(s.args.size(), 2u);
      EXPECT_EQ(s.label.rfind("SETUP" + std::to_string(setup + 1), 0), 0u) << "a ROTATE of another setup, line " << s.line;
      ASSERT_TRUE(s.args[0] == "XAXIS" || s.args[0] == "YAXIS" || s.args[0] == "ZAXIS") << s.args[0];
      rotations[setup].steps.emplace_back(s.args[0][0], number(s, 1));
      at.reset();  // the operator turns the part
    }
    if (s.major == "SNSLCT") {
      ASSERT_EQ(s.args.size(), 1u);
      ASSERT_FALSE(open) << "SNSLCT inside MEAS at line " << s.line;
      sensor = s.args[0].substr(2, s.args[0].size() - 3);
      EXPECT_TRUE(sensors.count(sensor)) << "SNSLCT of an undefined sensor " << sensor;
    }
    if (s.major == "FEAT" && s.args.at(0) != "POINT") {
      ASSERT_TRUE(s.args[0] == "PLANE" || s.args[0] == "CIRCLE" || s.args[0] == "CYLNDR") << s.args[0];
      const std::size_t c = s.args[0] == "PLANE" ? 1 : 2;  // CIRCLE and CYLNDR say INNER or OUTER first
      EXPECT_EQ(s.args.at(c), "CART");
      if (manual) datumPlanes[s.label] = DatumPlane{vec3(s, c + 1), vec3(s, c + 4), {}};
      else nominalOf[s.label] = {s.args[0], vec3(s, c + 4)};
      continue;
    }
    if (s.major == "FEAT") {
      EXPECT_EQ(s.args.at(1), "CART");
      featurePoint[s.label] = vec3(s, 2);
    }
    if (manual && (s.major == "MEAS" || s.major == "PTMEAS" || s.major == "ENDMES")) {  // a datum plane probed by hand
      if (s.major == "MEAS") {
        ASSERT_FALSE(openDatum);
        EXPECT_EQ(s.args.at(0), "PLANE");
        EXPECT_EQ(s.args.at(2), "3");
        openDatum = s.args.at(1).substr(2, s.args.at(1).size() - 3);
        ASSERT_TRUE(datumPlanes.count(*openDatum));
      } else if (s.major == "PTMEAS") {
        ASSERT_TRUE(openDatum);
        EXPECT_LT((vec3(s, 4) - datumPlanes[*openDatum].vector).norm(), 1e-9);
        datumPlanes[*openDatum].hits.push_back(vec3(s, 1));
      } else {
        ASSERT_TRUE(openDatum);
        EXPECT_EQ(datumPlanes[*openDatum].hits.size(), 3u);
        openDatum.reset();
      }
      continue;
    }
    if (s.major == "MEAS") {
      ASSERT_FALSE(open) << "MEAS inside MEAS at line " << s.line;
      const std::string f = s.args.at(1).substr(2, s.args.at(1).size() - 3);
      ASSERT_TRUE(featurePoint.count(f)) << "MEAS of an undefined feature " << f;
      EXPECT_FALSE(sensor.empty()) << "MEAS before any SNSLCT";
      open = Measured{setup, sensor, featurePoint[f], Vec3::Zero(), at, f};
      afterPtmeas = false;
    }
    if (s.major == "GOTO") {
      ASSERT_FALSE(open) << "GOTO inside MEAS at line " << s.line << " (a point is measured from where the probe is)";
      at = vec3(s, 0);
    }
    if (s.major == "PTMEAS") {
      ASSERT_TRUE(open);
      EXPECT_FALSE(afterPtmeas) << "two PTMEAS in one MEAS at line " << s.line;
      EXPECT_EQ(s.args.at(0), "CART");
      EXPECT_LT((vec3(s, 1) - open->point).norm(), 1e-9) << "PTMEAS is not its feature's point";
      open->vector = vec3(s, 4);
      afterPtmeas = true;
    }
    if (s.major == "ENDMES") {
      ASSERT_TRUE(open && afterPtmeas);
      measured.push_back(*open);
      open.reset();
    }
  }
  // The sensors' ball is the probe's (a straight probe's offset, a bent one's ball_radius).
  const json& params = report.at("plugins").at("probe").at("params");
  EXPECT_NEAR(ballRadius, params.value("ball_radius", params.value("offset", 0.0)), 1e-4);
  // Every PIP point once, in its setup, in the order of the report's sequence.
  std::size_t m = 0;
  std::map<std::string, std::pair<int, std::string>> pointOf;  // point label -> (setup, feature)
  const json& setups = report.at("setups");
  const json& pips = report.at("pips");
  const json& sequences = report.at("sequence").at("setups");
  ASSERT_EQ(sequences.size(), setups.size());
  for (std::size_t s = 0; s < setups.size(); ++s) {
    const json& alignment = setups[s].at("alignment");
    if (alignment.at("kind") == "datums") {
      checkDatumAlignment(alignment, pips, alignments[static_cast<int>(s)], datumFeature, datumPlanes, static_cast<int>(s));
      EXPECT_TRUE(alignments[static_cast<int>(s)].recalled) << "setup " << s + 1;
    } else {
      // The operator's alignment: the setup's rotations turn its direction up the ram.
      EXPECT_EQ(alignment.at("kind"), "operator");
      EXPECT_FALSE(alignment.at("reason").get<std::string>().empty());
      ASSERT_TRUE(rotations.count(static_cast<int>(s)));
      const Turns& turns = rotations[static_cast<int>(s)];
      EXPECT_LT((turns.inOrder() - turns.reversed()).norm(), 1e-6) << "setup " << s + 1 << ": its turns read two ways";
      EXPECT_LT((turns.inOrder() * vec3(setups[s].at("direction")).normalized() - Vec3::UnitZ()).norm(), 1e-5) << "setup " << s + 1;
    }
    const Eigen::Matrix3d onMachine = rotations.count(static_cast<int>(s)) ? rotations[static_cast<int>(s)].inOrder()
                                                                             : documentedTurn(vec3(setups[s].at("direction")).normalized());
    const json& seq = sequences[s];
    ASSERT_EQ(seq.at("setup").get<std::size_t>(), s + 1);
    // The sequence's order is every point of the setup's PIPs, once.
    std::set<std::pair<std::size_t, std::size_t>> planned, ordered;
    for (std::size_t p = 0; p < pips.size(); ++p)
      if (pips[p].at("setup").get<std::size_t>() == s + 1)
        for (std::size_t k = 0; k < pips[p].at("points").size(); ++k) planned.emplace(p + 1, k);
    for (const auto& o : seq.at("order")) EXPECT_TRUE(ordered.emplace(o.at("pip").get<std::size_t>(), o.at("point").get<std::size_t>()).second);
    EXPECT_EQ(ordered, planned) << "setup " << s + 1;
    for (const auto& o : seq.at("order")) {
      const json& pip = pips.at(o.at("pip").get<std::size_t>() - 1);
      const std::size_t k = o.at("point").get<std::size_t>();
      const Vec3 tip = vec3(pip.at("tip_direction"));
      ASSERT_LT(m, measured.size()) << "fewer measurements than PIP points";
      const Measured& got = measured[m++];
      EXPECT_EQ(got.setup, static_cast<int>(s));
      pointOf[got.label] = {static_cast<int>(s), pip.at("feature").get<std::string>()};
      // The nominal is the surface point, the vector its outward normal (the tip direction
      // for explicit tip-centre points, which have none).
      const json& move = pip.at("probing").at(k);
      const Vec3 surface = vec3(move.at("surface"));
      const Vec3 normal = move.at("normal").is_array() ? vec3(move["normal"]) : tip;
      EXPECT_LT((got.point - surface).norm(), 1e-4) << pip["feature"] << " point " << k;
      EXPECT_LT((got.vector - normal).norm(), 1e-4) << pip["feature"] << " point " << k;
      // The ball centre in contact lies the ball's radius out along the normal from the nominal.
      if (move.at("normal").is_array()) {
        EXPECT_LT((vec3(move.at("tip")) - (surface + ballRadius * normal)).norm(), 1e-6);
      }
      EXPECT_LT((vec3(move.at("tip")) - vec3(pip.at("points").at(k))).norm(), 1e-9);
      const Vec3 head = sensors.at(got.sensor);
      if (pip.at("head_angles").is_array()) {
        // The sensor's angles are the machine's: its tip direction is the PIP's turned as the
        // part lies.
        EXPECT_EQ(head.z(), 1) << "an articulating-head PIP measured with a fixed sensor";
        EXPECT_NEAR(head.x(), pip["head_angles"][0].get<double>(), 1e-4);
        EXPECT_LT((polarTip(head.x(), head.y()) - onMachine * tip.normalized()).norm(), 1e-4)
            << pip["feature"] << ": sensor A " << head.x() << " B " << head.y() << " in setup " << s + 1;
      } else {
        EXPECT_EQ(head.z(), 0);
      }
      // The point is measured from its approach point, off the surface along the normal.
      const Vec3 approach = vec3(move.at("tip")) + move.at("approach_distance").get<double>() * normal;
      ASSERT_TRUE(got.from) << pip["feature"] << " point " << k << " measured with the probe nowhere";
      EXPECT_LT((*got.from - approach).norm(), 1e-3) << pip["feature"] << " point " << k;
    }
  }
  EXPECT_EQ(m, measured.size()) << "more measurements than PIP points";
  checkConstructions(report, pointOf, constructions);
  // One sensor per distinct head-angle pair on the machine (or the one fixed probe): no two alike.
  std::set<std::pair<long, long>> angles;
  for (const auto& [label, head] : sensors)
    EXPECT_TRUE(angles.emplace(std::lround(head.x() * 1e3), std::lround(head.y() * 1e3)).second) << "sensor " << label << " twice";
}

/// An example config's text, its data paths pointing at the data folder from anywhere.
std::string exampleText(const std::string& example) {
  std::string text = readText(sourceDir() / "configs/examples" / example);
  for (auto at = text.find("../../data/"); at != std::string::npos; at = text.find("../../data/")) text.replace(at, 11, "@DATA@/");
  return text;
}

json runWithExport(const std::string& example, const TempDir& dir) {
  std::string text = exampleText(example);
  text += "\nexports: [{plugin: dmis, params: {file: plan.dmi}}]\n";
  const auto config = dir.write(example, text);
  return runToReport(config, dir.path() / "out");
}

/// Replays a program against the scene, which the reference treats as solids: the probe swept
/// along every GOTO move and every probing move (approach point to contact and back) — the ball
/// as a tube along the move, and sampled every `step`: the stylus from the ball's centre along
/// the tip direction to its length (a straight half-line: beyond the scene) and, for a bent
/// probe, the head and ram from the joint up the setup direction; at each head index, the ball
/// of the stylus's reach about the joint. The probe's state is the
/// selected sensor's in the current setup: a PIP of that setup with the sensor's head angles
/// (its tip and setup directions). Returns the moves that collide, named by line.
std::vector<std::string> replay(const std::string& program, const json& report, const Scene& scene, double step) {
  const test::ReferenceCaster ref(scene);
  const json& probe = report.at("plugins").at("probe").at("params");
  const double ball = probe.value("ball_radius", probe.value("offset", 0.0));
  const double stem = probe.value("stylus_radius", probe.value("radius", 0.0));
  const double head = probe.value("head_radius", probe.value("ram_radius", 0.0));
  const double near = probe.value("near", 0.0);
  const double beyond = 4 * scene.bounds().diagonal().norm();
  // The ball touches the surface it probes; the program's coordinates have four decimals.
  const double slack = 2e-4;
  std::size_t points = 0;
  for (const auto& p : report.at("pips")) points += p.at("points").size();
  std::vector<std::string> hits;
  std::size_t meas = 0;
  const json* pip = nullptr;
  std::map<std::string, std::optional<std::pair<double, double>>> sensors;  // label -> head angles (none: fixed)
  std::size_t setup = 0;
  std::map<std::size_t, Turns> turns;  // setup -> its ROTATE statements
  std::optional<Vec3> at;
  auto blocked = [&](const Vec3& c) {
    const Vec3 v1 = vec3(pip->at("tip_direction")).normalized(), v2 = vec3(pip->at("setup_direction")).normalized();
    const bool bent = pip->value("bent", false) || pip->contains("d1_prime_solid_angle_sr");
    const double length = pip->at("tip_length").is_number() ? pip->at("tip_length").get<double>() : beyond;
    const double from = std::max(near, 1e-6);
    if (stem > 0 ? ref.tubeBlocked(c, v1, from, length, stem) : ref.segmentBlocked(c, v1, from, length)) return "the stylus";
    if (bent) {
      const Vec3 joint = c + length * v1;
      if (head > 0 ? ref.tubeBlocked(joint, v2, 0.0, beyond, head) : ref.segmentBlocked(joint, v2, 1e-6, beyond)) return "the head";
    }
    return "";
  };
  auto move = [&](const Vec3& a, const Vec3& b, bool endsInContact, bool startsInContact, int line) {
    const double length = (b - a).norm();
    if (length < 1e-12 || !pip) return;
    const Vec3 d = (b - a) / length;
    const double t0 = startsInContact ? slack : 0.0, t1 = endsInContact ? length - slack : length;
    std::string what = (ball > 0 ? ref.tubeHits(a, d, t0, t1, ball - slack) : ref.segmentHits(a, d, t0, t1)) ? "the ball" : "";
    const int n = std::max(1, static_cast<int>(std::ceil(length / step)));
    for (int i = 0; i <= n && what.empty(); ++i) {
      if ((i == 0 && startsInContact) || (i == n && endsInContact)) continue;  // the planned, checked state
      what = blocked(a + (length * i / n) * d);
    }
    if (!what.empty()) hits.push_back("line " + std::to_string(line) + ": " + what + " hits the part");
  };
  bool manual = false;  // the operator drives the probe (datum planes probed by hand): nothing to replay
  for (const auto& s : readDmis(program)) {
    if (s.major == "MODE") manual = s.args.size() == 1 && s.args[0] == "MAN";
    if (manual && (s.major == "MEAS" || s.major == "PTMEAS" || s.major == "ENDMES")) continue;
    if (s.major == "TEXT" && s.args.size() == 2 && s.args[1].rfind("'SETUP ", 0) == 0) {
      setup = std::stoul(s.args[1].substr(7));  // 'SETUP n: ...'
      at.reset();  // the operator turns the part; the probe starts above it
    }
    if (s.major == "ROTATE" && s.label.rfind("SETUP", 0) == 0) turns[setup].steps.emplace_back(s.args.at(0)[0], number(s, 1));
    if (s.major == "SNSDEF") {
      if (s.args.at(1) == "INDEX") sensors[s.label] = std::pair{number(s, 3), number(s, 4)};
      else sensors[s.label] = std::nullopt;
    }
    if (s.major == "SNSLCT") {
      const auto& angles = sensors.at(s.args.at(0).substr(2, s.args.at(0).size() - 3));
      // A head index turns the stylus and ball about the joint: every position they pass lies
      // within the stylus length and the ball's radius of it, which must be clear of the part.
      if (at && pip && pip->at("head_angles").is_array() && pip->at("tip_length").is_number()) {
        const double length = pip->at("tip_length").get<double>();
        const Vec3 joint = *at + length * vec3(pip->at("tip_direction")).normalized();
        if (ref.insideSolid(joint) || ref.tubeHits(joint, Vec3::UnitZ(), 0.0, 1e-9, length + ball))
          hits.push_back("line " + std::to_string(s.line) + ": the head index sweeps the stylus through the part");
      }
      // The PIP of this setup whose tip direction, turned as the part lies, is the sensor's.
      pip = nullptr;
      const Eigen::Matrix3d onMachine =
          turns.count(setup) ? turns[setup].inOrder() : documentedTurn(vec3(report.at("setups").at(setup - 1).at("direction")).normalized());
      for (const auto& p : report.at("pips"))
        if (p.at("setup").get<std::size_t>() == setup &&
            (!angles || (std::abs(p.at("head_angles")[0].get<double>() - angles->first) < 1e-4 &&
                         (polarTip(angles->first, angles->second) - onMachine * vec3(p.at("tip_direction")).normalized()).norm() < 1e-4)))
          pip = &p;
      EXPECT_TRUE(pip) << "line " << s.line << ": a sensor no PIP of setup " << setup << " uses";
      at.reset();  // a head index turns the stylus about the joint, above the scene: the next GOTO says where the ball is
    }
    if (s.major == "MEAS") ++meas;
    if (s.major == "GOTO") {
      const Vec3 to = vec3(s, 0);
      if (at) move(*at, to, false, false, s.line);
      at = to;
    }
    if (s.major == "PTMEAS") {
      EXPECT_TRUE(at) << "PTMEAS with the probe nowhere, line " << s.line;
      if (!at) continue;
      const Vec3 contact = vec3(s, 1) + ball * vec3(s, 4).normalized();
      move(*at, contact, true, false, s.line);
      move(contact, *at, false, true, s.line);
    }
  }
  EXPECT_EQ(meas, points) << "MEAS blocks and PIP points differ";
  return hits;
}

Scene sceneOf(const std::filesystem::path& config) {
  const ConfigNode root = ConfigNode::loadFile(config);
  app::SceneSetup setup = app::loadScene(root, test::host(), 1.0, NullProgress::instance());
  return std::move(setup.scene);
}

// Every move of the straight-probe examples' programs, replayed against the part: none collides.
TEST(Dmis, StraightProbeProgramsReplayWithoutACollision) {
  for (const char* example : {"tslot.yaml", "ctc01-straight.yaml", "tslot-approach.yaml"}) {
    SCOPED_TRACE(example);
    TempDir dir;
    std::string text = exampleText(example) + "\nexports: [{plugin: dmis, params: {file: plan.dmi}}]\n";
    const auto config = dir.write(example, text);
    const json r = runToReport(config, dir.path() / "out");
    const std::string program = readText(dir.path() / "out/plan.dmi");
    checkAgainstReport(program, r);
    const auto hits = replay(program, r, sceneOf(config), 0.25);
    EXPECT_TRUE(hits.empty()) << hits.size() << " collisions, first " << (hits.empty() ? "" : hits.front());
  }
}

// The articulating-head examples' programs, replayed with the stylus along each PIP's tip
// direction and the head up the ram from the joint: none collides.
TEST(Dmis, ArticulatingHeadProgramsReplayWithoutACollision) {
  for (const char* example : {"ctc03-ph10.yaml", "ctc01-ph10.yaml"}) {
    SCOPED_TRACE(example);
    TempDir dir;
    const auto config = dir.write(example, exampleText(example) + "\nexports: [{plugin: dmis, params: {file: plan.dmi}}]\n");
    const json r = runToReport(config, dir.path() / "out");
    const std::string program = readText(dir.path() / "out/plan.dmi");
    const auto hits = replay(program, r, sceneOf(config), 0.25);
    EXPECT_TRUE(hits.empty()) << hits.size() << " collisions, first " << (hits.empty() ? "" : hits.front());
  }
}

// The replay can fail: the same program with the clearance moves left out drives the probe
// through the part between points.
TEST(Dmis, TheReplayCatchesAMoveThroughThePart) {
  TempDir dir;
  const auto config = dir.write("ctc01.yaml", exampleText("ctc01-straight.yaml") + "\nexports: [{plugin: dmis, params: {file: plan.dmi}}]\n");
  const json r = runToReport(config, dir.path() / "out");
  std::string program = readText(dir.path() / "out/plan.dmi");
  // Move the approach point of one point on the plate's top face (z = 0, normal +Z) 5 mm into
  // the plate: the move down to it goes through the part.
  std::istringstream in(program);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  std::optional<std::size_t> lastGoto, moved;
  for (std::size_t i = 0; i < lines.size() && !moved; ++i) {
    if (lines[i].rfind("GOTO/", 0) == 0) lastGoto = i;
    if (lines[i].rfind("PTMEAS/CART,", 0) == 0 && lastGoto) {
      std::vector<double> v;
      std::stringstream args(lines[i].substr(12));
      for (std::string x; std::getline(args, x, ',');) v.push_back(std::stod(x));
      if (v.size() == 6 && std::abs(v[2]) < 1e-9 && std::abs(v[5] - 1) < 1e-9) {
        lines[*lastGoto] = "GOTO/" + std::to_string(v[0]) + "," + std::to_string(v[1]) + ",-5.0";
        moved = *lastGoto;
      }
    }
  }
  ASSERT_TRUE(moved) << "no point on the top face";
  std::string cut;
  for (const auto& l : lines) cut += l + "\n";
  EXPECT_FALSE(replay(cut, r, sceneOf(config), 0.25).empty());
}

TEST(Dmis, StraightProbePlanWithVerifiedApproachesReadsBack) {
  TempDir dir;
  const json r = runWithExport("tslot-approach.yaml", dir);
  ASSERT_EQ(r.at("exports").size(), 1u);
  EXPECT_EQ(r["exports"][0].at("files"), json::array({"plan.dmi"}));
  ASSERT_FALSE(r.at("approach").is_null());
  int withPath = 0;
  for (const auto& pip : r.at("pips"))
    for (const auto& p : pip.at("approach").at("points")) withPath += p.at("path").size() > 2;
  EXPECT_GT(withPath, 0) << "the example should have planned (non-straight) approaches";
  checkAgainstReport(readText(dir.path() / "out/plan.dmi"), r);
}

TEST(Dmis, ArticulatingHeadPlanReadsBackWithItsHeadAngles) {
  TempDir dir;
  const json r = runWithExport("ctc03-ph10.yaml", dir);
  std::set<std::string> pairs;
  for (const auto& pip : r.at("pips")) pairs.insert(pip.at("head_angles").dump());
  EXPECT_GT(pairs.size(), 1u) << "the example should use several head orientations";
  const std::string program = readText(dir.path() / "out/plan.dmi");
  checkAgainstReport(program, r);
  for (const auto& line : readDmis(program)) EXPECT_LE(line.args.size(), 12u);
  std::istringstream lines(program);
  for (std::string l; std::getline(lines, l);) EXPECT_LE(l.size(), 80u) << l;
}

// CTC-01 flat on the table with the articulating head: the setup is aligned by three datum
// planes it measures (the top, the -X end, a lug's +Y end), and the datum system the program
// sets, turns and moves gives back part coordinates on a part placed anywhere; the faces' planes
// are constructed from their points; every move replays clean.
TEST(Dmis, ADatumAlignedProgramRecoversPartCoordinates) {
  TempDir dir;
  const auto config = dir.write("ctc01-program.yaml", exampleText("ctc01-program.yaml"));
  const json r = runToReport(config, dir.path() / "out");
  ASSERT_EQ(r.at("setups").size(), 1u);
  const json& alignment = r["setups"][0].at("alignment");
  ASSERT_EQ(alignment.at("kind"), "datums") << alignment.dump();
  std::vector<std::string> names;
  for (const auto& d : alignment.at("datums")) names.push_back(d.at("feature").get<std::string>() + ":" + d.at("axis").get<std::string>());
  EXPECT_EQ(names, (std::vector<std::string>{"top:z", "side:x", "lug-end:y"}));
  const std::string program = readText(dir.path() / "out/plan.dmi");
  checkAgainstReport(program, r);
  int datset = 0, constructed = 0;
  for (const auto& s : readDmis(program)) {
    datset += s.major == "DATSET";
    constructed += s.major == "CONST";
  }
  EXPECT_EQ(datset, 1);
  EXPECT_EQ(constructed, 3) << "the three faces' planes";
  const auto hits = replay(program, r, sceneOf(config), 0.25);
  EXPECT_TRUE(hits.empty()) << hits.size() << " collisions, first " << (hits.empty() ? "" : hits.front());
  // The check can fail: the part's origin moved the wrong way, or a datum's axis word changed.
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{{"TRANS/XORIG,400.0000", "TRANS/XORIG,-400.0000"},
                                                                                 {",XDIR,XORIG,", ",YDIR,XORIG,"}}) {
    std::string wrong = program;
    const auto at = wrong.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    wrong.replace(at, from.size(), to);
    ::testing::TestPartResultArray failures;
    {
      ::testing::ScopedFakeTestPartResultReporter reporter(::testing::ScopedFakeTestPartResultReporter::INTERCEPT_ONLY_CURRENT_THREAD,
                                                           &failures);
      checkAgainstReport(wrong, r);
    }
    EXPECT_GT(failures.size(), 0) << from << " -> " << to;
  }
}

// A boss on a plate, measured with the articulating head: its side is fitted as a cylinder
// (Ø30, 25 long, outer, a whole turn) and constructed from its eight points, its top as a plane;
// with the points moved to one height the exporter constructs a circle instead. The setup has no
// three datum planes: the report says why the operator aligns the part.
TEST(Dmis, ABossIsConstructedAsACylinderOrACircleFromItsPoints) {
  TempDir dir;
  const auto config = dir.write("boss.yaml", R"(task: inspection
scene:
  bodies:
    - {name: plate, box: {min: [-60, -60, -20], max: [60, 60, 0]}, role: workpiece}
    - {name: boss, cylinder: {from: [0, 0, 0], to: [0, 0, 25], radius: 15, segments: 48}, role: workpiece}
features:
  - {name: boss-side, body: boss, face: 0, samples: 8}
  - {name: boss-top, body: boss, face: 2, samples: 4}
setups: {from: list, directions: [[0, 0, 1]]}
probe:
  plugin: articulating-head
  params: {stylus_length: 30, ball_radius: 1, head_radius: 5, a_range: [0, 105], b_range: [-180, 180], step_deg: 7.5}
accessibility: {plugin: embree, params: {resolution: 32}}
cone: {plugin: cubemap}
setup_cover: {plugin: exact}
exports: [{plugin: dmis, params: {file: plan.dmi}}]
)");
  json r = runToReport(config, dir.path() / "out");
  ASSERT_EQ(r.at("features").size(), 2u);
  const json& side = r["features"][0];
  ASSERT_TRUE(side.contains("geometry")) << side.dump();
  const json& g = side.at("geometry");
  EXPECT_EQ(g.at("type"), "cylinder");
  EXPECT_NEAR(g.at("radius").get<double>(), 15, 1e-9);
  EXPECT_NEAR(g.at("length").get<double>(), 25, 1e-9);
  EXPECT_LT((vec3(g.at("point")) - Vec3(0, 0, 12.5)).norm(), 1e-9);
  EXPECT_GT(std::abs(vec3(g.at("axis")).z()), 1 - 1e-12);
  EXPECT_EQ(g.at("arc_deg"), 360.0);
  EXPECT_FALSE(g.at("inner").get<bool>());
  EXPECT_EQ(r["features"][1].at("geometry").at("type"), "plane");
  ASSERT_EQ(side.at("setup"), 1) << "the boss's side should be measured";
  const std::string program = readText(dir.path() / "out/plan.dmi");
  checkAgainstReport(program, r);
  EXPECT_NE(program.find("F(BOSS_SIDE)=FEAT/CYLNDR,OUTER,CART,0.0000,0.0000,12.5000,"), std::string::npos) << program;
  EXPECT_NE(program.find("CONST/CYLNDR,F(BOSS_SIDE),BF,FA(BOSS_SIDE_"), std::string::npos);
  EXPECT_NE(program.find("CONST/PLANE,F(BOSS_TOP),BF,FA(BOSS_TOP_"), std::string::npos);
  const json& alignment = r["setups"][0].at("alignment");
  EXPECT_EQ(alignment.at("kind"), "operator");
  EXPECT_NE(alignment.at("reason").get<std::string>().find("x and y axes"), std::string::npos) << alignment.dump();
  // The side's points moved to one height: a circle there.
  for (auto& pip : r["pips"])
    if (pip.at("feature") == "boss-side")
      for (auto& m : pip["probing"]) m["surface"][2] = 10.0;
  const auto exporter = host().create<PlanExporter>("export", "dmis", params("export", "dmis"));
  const auto written = exporter->write(r, dir.path());
  ASSERT_EQ(written.size(), 1u);
  const std::string circle = readText(written[0]);
  int circles = 0;
  for (const auto& s : readDmis(circle)) {
    if (s.major != "FEAT" || s.args.at(0) != "CIRCLE") continue;
    ++circles;
    EXPECT_EQ(s.label, "BOSS_SIDE");
    EXPECT_EQ(s.args.at(1), "OUTER");
    EXPECT_LT((vec3(s, 3) - Vec3(0, 0, 10)).norm(), 1e-4);
    EXPECT_NEAR(number(s, 9), 30, 1e-4) << "the circle's diameter";
  }
  EXPECT_EQ(circles, 1) << circle;
  EXPECT_NE(circle.find("CONST/CIRCLE,F(BOSS_SIDE),BF,FA(BOSS_SIDE_"), std::string::npos);
  EXPECT_EQ(circle.find("CYLNDR"), std::string::npos);
}

/// A program's statements as written, without its `$$` comments.
std::vector<std::string> statementsOf(const std::string& program) {
  std::vector<std::string> out;
  std::istringstream in(program);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("$$", 0) != 0 && !line.empty()) out.push_back(line);
  return out;
}

/// The statements of one planned point as worked out by hand: the move to its approach point,
/// the point feature (the nominal on the surface, its outward normal), its measurement from there.
std::vector<std::string> pointBlock(const std::string& label, const std::string& approach, const std::string& nominal) {
  return {"GOTO/" + approach, "F(" + label + ")=FEAT/POINT,CART," + nominal, "MEAS/POINT,F(" + label + "),1",
          "PTMEAS/CART," + nominal, "ENDMES"};
}

/// The end of the toy parts' configs: a raster backend, an exact cover, the `dmis` exporter.
constexpr const char* kToyTail = R"(accessibility: {plugin: raster, params: {resolution: 32}}
setup_cover:   {plugin: exact}
output:        {images: false}
exports: [{plugin: dmis, params: {file: plan.dmi}}]
)";

/// How a toy part's one-setup program opens, by hand: the exporter's approach and retract
/// distances (5), the straight probe's sensor (the exporter's stylus length 50, the ball's
/// diameter 2 for an offset of 1), the setup's direction up the ram and its turns (Z phi, X
/// theta, Z phi).
std::vector<std::string> toyHead(const std::string& title, const std::string& direction, const std::string& phi,
                                 const std::string& theta) {
  return {"DMISMN/'" + title + "',05.3", "UNITS/MM,ANGDEC", "MODE/PROG,MAN", "SNSET/APPRCH,5.0000", "SNSET/RETRCT,5.0000",
          "S(PROBE)=SNSDEF/PROBE,FIXED,CART,0,0,-50.0000,0,0,-1,2.0000",
          "TEXT/OPER,'SETUP 1: PART DIRECTION " + direction + " UP'", "D(SETUP1Z)=ROTATE/ZAXIS," + phi,
          "D(SETUP1X)=ROTATE/XAXIS," + theta, "D(SETUP1)=ROTATE/ZAXIS," + phi, "SNSLCT/S(PROBE)"};
}

/// Whether `program` is `head`, then a descent from the clearance plane to the first point's
/// approach point (`above` of it), the points' blocks in `order`, and the rise from the last
/// approach point to `above` of it, then ENDFIL.
bool isProgram(const std::vector<std::string>& program, const std::vector<std::string>& head,
               const std::vector<std::vector<std::string>>& blocks, const std::vector<std::string>& above,
               const std::vector<std::size_t>& order) {
  std::vector<std::string> expected = head;
  expected.push_back("GOTO/" + above[order.front()]);
  for (std::size_t i : order) expected.insert(expected.end(), blocks[i].begin(), blocks[i].end());
  expected.push_back("GOTO/" + above[order.back()]);
  expected.push_back("ENDFIL");
  return program == expected;
}

// A one-setup toy part whose program is worked out by hand: a 40 x 40 x 20 block tilted 30
// degrees about X (the config's transform), two points on its top face, whose outward normal
// is now n = Rx(30) z = (0, -1/2, sqrt(3)/2). The one setup rests the block on its bottom: n up.
// Turning n onto +Z: phi = atan2(0, -1/2) = 180, theta = 30, so Z 180, X 30, Z 180 — together
// Rx(-30), read either way: on the machine the block lies untilted and the points are
// (10, 10, 10) and (-10, -10, 10), probed straight down. The nominals are the top face's
// corners' points Rx(30) (+-10, +-10, 10) = (10, 3.6603, 13.6603) and (-10, -13.6603, 3.6603);
// the ball (offset 1) centre in contact is 1 along n, the approach point 5 more (SNSET/APPRCH):
// 6 n off the surface; the clearance plane is 10 above the highest point along n (the block's
// top, local z = 10), so 4 n above an approach point. A move between the two approach points
// (both 6 above the top face, over it) is straight.
TEST(Dmis, ATiltedBlocksProgramIsTheOneWorkedOutByHand) {
  TempDir dir;
  const auto config = dir.write("tilt.yaml", R"(task: inspection
scene:
  bodies:
    - {name: block, box: {min: [-20, -20, -10], max: [20, 20, 10]}, transform: {rotation_deg: [30, 0, 0]}, role: workpiece}
features:
  - name: top
    points: [[10, 3.660254037844386, 13.660254037844386], [-10, -13.660254037844386, 3.660254037844386]]
    normals: [[0, -0.5, 0.8660254037844386], [0, -0.5, 0.8660254037844386]]
probe:         {plugin: straight, params: {offset: 1}}
)" + std::string(kToyTail));
  const json r = runToReport(config, dir.path() / "out");
  const std::string text = readText(dir.path() / "out/plan.dmi");
  const auto head = toyHead("TILT", "0.000 -0.500 0.866", "180.0000", "30.0000");
  // Approach points: nominal + 6 n; above them: + 4 n more.
  const std::vector<std::vector<std::string>> blocks = {
      pointBlock("TOP_1", "10.0000,0.6603,18.8564", "10.0000,3.6603,13.6603,0.0000,-0.5000,0.8660"),
      pointBlock("TOP_2", "-10.0000,-16.6603,8.8564", "-10.0000,-13.6603,3.6603,0.0000,-0.5000,0.8660")};
  const std::vector<std::string> above = {"10.0000,-1.3397,22.3205", "-10.0000,-18.6603,12.3205"};
  const auto program = statementsOf(text);
  EXPECT_TRUE(isProgram(program, head, blocks, above, {0, 1}) || isProgram(program, head, blocks, above, {1, 0})) << text;
  // The turns, read both ways, are Rx(-30): the part's points and normal on the machine.
  Turns turns;
  for (const auto& st : readDmis(text))
    if (st.major == "ROTATE") turns.steps.emplace_back(st.args.at(0)[0], number(st, 1));
  const double c = std::sqrt(3.0) / 2, h = 0.5;
  Eigen::Matrix3d byHand;
  byHand << 1, 0, 0, 0, c, h, 0, -h, c;
  EXPECT_LT((turns.inOrder() - byHand).norm(), 1e-6);
  EXPECT_LT((turns.reversed() - byHand).norm(), 1e-6);
  EXPECT_LT((byHand * Vec3(10, 3.660254037844386, 13.660254037844386) - Vec3(10, 10, 10)).norm(), 1e-9);
  EXPECT_LT((byHand * Vec3(0, -0.5, c) - Vec3::UnitZ()).norm(), 1e-12);
  checkAgainstReport(text, r);
  const auto hits = replay(text, r, sceneOf(config), 0.25);
  EXPECT_TRUE(hits.empty()) << hits.front();
}

// A bore worked out by hand: a ring (outer radius 30, bore 10 across its sides from the axis,
// 20 high, 48 sides, as an OFF mesh written here) probed at the middle of the four sides the
// axes cross, at half height: nominal (10 cos a, 10 sin a, 10) for a = 0, 90, 180, 270, outward
// normal (out of the material, into the bore) -(cos a, sin a, 0). The ball (offset 1) touches at radius 9; its approach point is 5 more
// toward the axis, at radius 4; the clearance plane is 10 above the top, z = 30. The shortest
// tour goes round the square of approach points (side 4 sqrt 2, the diagonals 8): each move to
// a neighbour 90 degrees on, straight inside the bore. Every position the ball passes, sampled,
// lies inside the bore (radius 9 at most, in contact) or above the ring.
TEST(Dmis, ABoresProgramIsTheOneWorkedOutByHand) {
  TempDir dir;
  const int n = 48;
  std::ostringstream off;
  off << "OFF\n" << 4 * n << " " << 8 * n << " 0\n" << std::setprecision(17);
  const double corner = 10 / std::cos(M_PI / n);  // the bore's sides 10 from its axis
  for (const auto& [radius, z] : std::vector<std::pair<double, double>>{{30, 0}, {30, 20}, {corner, 0}, {corner, 20}})
    for (int i = 0; i < n; ++i) {
      const double a = 2 * M_PI * (i + 0.5) / n;  // corners half a side off the axes: sides across them
      off << radius * std::cos(a) << " " << radius * std::sin(a) << " " << z << "\n";
    }
  auto quad = [&](int a, int b, int c, int d) { off << "3 " << a << " " << b << " " << c << "\n3 " << a << " " << c << " " << d << "\n"; };
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n, ob = 0, ot = n, ib = 2 * n, it = 3 * n;
    quad(ob + i, ob + j, ot + j, ot + i);  // outer wall, outward
    quad(ib + i, it + i, it + j, ib + j);  // the bore, toward the axis
    quad(ot + i, ot + j, it + j, it + i);  // top, up
    quad(ob + i, ib + i, ib + j, ob + j);  // bottom, down
  }
  dir.write("ring.off", off.str());
  const auto config = dir.write("bore.yaml", R"(task: inspection
scene:
  bodies:
    - {name: ring, mesh: ring.off, role: workpiece}
features:
  - {name: bore, points: [[10, 0, 10], [0, 10, 10], [-10, 0, 10], [0, -10, 10]], normals: [[-1, 0, 0], [0, -1, 0], [1, 0, 0], [0, 1, 0]]}
setups:        {from: list, directions: [[0, 0, 1]]}
probe:         {plugin: straight, params: {offset: 1, radius: 0.5}}
)" + std::string(kToyTail));
  const json r = runToReport(config, dir.path() / "out");
  const std::string text = readText(dir.path() / "out/plan.dmi");
  const auto head = toyHead("BORE", "0.000 0.000 1.000", "0.0000", "0.0000");  // +Z up: no turn
  const std::vector<std::vector<std::string>> blocks = {
      pointBlock("BORE_1", "4.0000,0.0000,10.0000", "10.0000,0.0000,10.0000,-1.0000,0.0000,0.0000"),
      pointBlock("BORE_2", "0.0000,4.0000,10.0000", "0.0000,10.0000,10.0000,0.0000,-1.0000,0.0000"),
      pointBlock("BORE_3", "-4.0000,0.0000,10.0000", "-10.0000,0.0000,10.0000,1.0000,0.0000,0.0000"),
      pointBlock("BORE_4", "0.0000,-4.0000,10.0000", "0.0000,-10.0000,10.0000,0.0000,1.0000,0.0000")};
  const std::vector<std::string> above = {"4.0000,0.0000,30.0000", "0.0000,4.0000,30.0000", "-4.0000,0.0000,30.0000",
                                          "0.0000,-4.0000,30.0000"};
  const auto program = statementsOf(text);
  bool matched = false;
  for (std::size_t first = 0; first < 4; ++first)
    for (int way : {1, 3}) {  // round the square either way, from any corner
      std::vector<std::size_t> order;
      for (std::size_t k = 0; k < 4; ++k) order.push_back((first + static_cast<std::size_t>(way) * k) % 4);
      matched = matched || isProgram(program, head, blocks, above, order);
    }
  EXPECT_TRUE(matched) << text;
  // Every ball position along the program's moves (the PTMEAS touch from its approach point
  // included), sampled every 0.05 mm, is inside the bore or above the ring.
  std::optional<Vec3> at;
  for (const auto& st : readDmis(text)) {
    if (st.major != "GOTO" && st.major != "PTMEAS") continue;
    const Vec3 to = st.major == "GOTO" ? vec3(st, 0) : vec3(st, 1) + 1.0 * vec3(st, 4);
    if (at)
      for (int k = 0; k <= 400; ++k) {
        const Vec3 q = *at + (to - *at) * (k / 400.0);
        EXPECT_TRUE(q.z() >= 21 - 1e-9 || std::hypot(q.x(), q.y()) <= 9 + 1e-9) << "line " << st.line << ": " << q.transpose();
      }
    if (st.major == "GOTO") at = to;
  }
  checkAgainstReport(text, r);
  const auto hits = replay(text, r, sceneOf(config), 0.25);
  EXPECT_TRUE(hits.empty()) << hits.front();
}

TEST(Dmis, TheReaderCatchesAProgramThatDoesNotMatch) {
  // The checks can fail: a program with one point moved is refused.
  TempDir dir;
  const json r = runWithExport("tslot.yaml", dir);
  std::string program = readText(dir.path() / "out/plan.dmi");
  const auto at = program.find("PTMEAS/CART,");
  ASSERT_NE(at, std::string::npos);
  const auto comma = program.find(',', at + 12);
  program.replace(at + 12, comma - at - 12, "123.4567");
  ::testing::TestPartResultArray failures;
  {
    ::testing::ScopedFakeTestPartResultReporter reporter(::testing::ScopedFakeTestPartResultReporter::INTERCEPT_ONLY_CURRENT_THREAD,
                                                         &failures);
    checkAgainstReport(program, r);
  }
  EXPECT_GT(failures.size(), 0);
}

TEST(Dmis, ConfigErrorsAreNamed) {
  TempDir dir;
  auto run = [&](const std::string& extra) {
    std::string text = exampleText("tslot.yaml") + "\n" + extra + "\n";
    const auto config = dir.write("c.yaml", text);
    return cli("validate " + config.string());
  };
  auto r = run("exports: [{plugin: dmis, params: {file: ../escape.dmi}}]");
  EXPECT_EQ(r.exit, 3) << r.out;
  EXPECT_NE(r.out.find("a file name in the output folder"), std::string::npos) << r.out;
  r = run("exports: [{plugin: dmiss}]");
  EXPECT_EQ(r.exit, 3) << r.out;
  EXPECT_NE(r.out.find("dmis"), std::string::npos) << r.out;
  const auto calibration = dir.write("cal.yaml", exampleText("paper-tracker.yaml") +
                                                     "\nexports: [{plugin: dmis}]\n");
  r = cli("validate " + calibration.string());
  EXPECT_EQ(r.exit, 3) << r.out;
  EXPECT_NE(r.out.find("reads vantage.inspection/1 reports"), std::string::npos) << r.out;
}

}  // namespace
