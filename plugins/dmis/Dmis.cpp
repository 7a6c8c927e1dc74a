// `dmis`: the inspection plan as a DMIS (ANSI/ISO 22093) program. One sensor per probe
// orientation the plan uses (the straight probe, or each articulating-head angle pair); per setup
// an operator message, the part's alignment — by three datum planes the setup measures (probed by
// hand, DATDEF, DATSET, turned and moved onto the part's coordinates) or, without them, the
// part's orientation for the operator — the report's sequence move by move, every point a
// surface nominal with its outward normal, and the faces that are planes and cylinders
// constructed from their points. Read from the report alone (docs/report.md, docs/plugins.md).
#include <array>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>

#include "vantage/Error.h"
#include "vantage/Exporter.h"
#include "vantage/Files.h"
#include "vantage/PluginLibrary.h"
#include "vantage/Types.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace vantage::plugins {
namespace {

/// A DMIS program, a line at a time. Statements over 80 characters are continued on the next line after a '$' (DMIS's rule),
/// broken after a comma.
class Program {
 public:
  /// A comment, wrapped at spaces into lines of at most 80 characters.
  void comment(const std::string& text) {
    std::string line = "$$";
    std::istringstream words(text);
    for (std::string w; words >> w;) {
      if (line.size() > 2 && line.size() + 1 + w.size() > 80) {
        lines_.push_back(line);
        line = "$$";
      }
      line += " " + w.substr(0, 77);
    }
    lines_.push_back(line);
  }
  void statement(const std::string& text) {
    std::string rest = text;
    while (rest.size() > 80) {
      // The last comma before column 79 that is not inside a quoted text.
      std::size_t cut = std::string::npos;
      bool quoted = false;
      for (std::size_t i = 0; i < 79; ++i) {
        if (rest[i] == '\'') quoted = !quoted;
        else if (rest[i] == ',' && !quoted && i > 0) cut = i;
      }
      if (cut == std::string::npos) break;
      lines_.push_back(rest.substr(0, cut + 1) + "$");
      rest = rest.substr(cut + 1);
    }
    lines_.push_back(rest);
  }
  std::string text() const {
    std::string out;
    for (const auto& l : lines_) out += l + "\n";
    return out;
  }

 private:
  std::vector<std::string> lines_;
};

std::string num(double v, int decimals = 4) {
  if (std::abs(v) < 0.5 * std::pow(10.0, -decimals)) v = 0;  // no "-0.0000"
  std::ostringstream os;
  os << std::fixed << std::setprecision(decimals) << v;
  return os.str();
}

/// DMIS text: upper case, no quote marks, at most `max` characters.
std::string text(const std::string& s, std::size_t max = 60) {
  std::string out;
  for (char c : s) {
    if (c == '\'' || c == '\n' || c == '\r') c = ' ';
    out += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  }
  return out.substr(0, max);
}

/// "x,y,z" with four decimals, as every position and vector of the program is written.
std::string xyz(const Vec3& v) { return num(v.x()) + "," + num(v.y()) + "," + num(v.z()); }

/// A move of the ball's centre to `w`.
void goTo(Program& dmis, const Vec3& w) { dmis.statement("GOTO/" + xyz(w)); }

/// How the part is turned on the machine in a setup whose direction is `up` (docs/plugins.md,
/// `dmis`): R = Rz(φ)·Rx(θ)·Rz(φ), φ = atan2(up.x, up.y) (0 for `up` along ±Z), θ = up's angle
/// from +Z, which turns `up` onto the ram's +Z. The program says it by three ROTATEs, about Z by
/// φ, X by θ and Z by φ: the same R whether each turns about the axes of the system before it or
/// about the machine's, for the two readings of a sequence give its product in the two orders,
/// which are one for a symmetric sequence.
struct SetupTurn {
  Vec3 up;  ///< the setup direction, unit
  double phiDeg = 0, thetaDeg = 0;
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
};

SetupTurn setupTurn(const Vec3& up) {
  SetupTurn t;
  t.up = up;
  const double across = std::hypot(up.x(), up.y());
  const double phi = across > 1e-12 ? std::atan2(up.x(), up.y()) : 0.0, theta = std::atan2(across, up.z());
  t.phiDeg = phi * 180 / M_PI;
  t.thetaDeg = theta * 180 / M_PI;
  t.r = (Eigen::AngleAxisd(phi, Vec3::UnitZ()) * Eigen::AngleAxisd(theta, Vec3::UnitX()) * Eigen::AngleAxisd(phi, Vec3::UnitZ()))
            .toRotationMatrix();
  return t;
}

/// The probe a PIP uses, on the machine: for an articulating head its angles there — A as
/// planned (the stylus's angle from the ram), B the azimuth of its tip direction turned by the
/// setup's R, from the machine's +X toward +Y (0 where A is 0: every B is the same stylus) — as
/// the plan's B is measured from the part's x axis (docs/plugins.md, "Head angles").
struct MachineProbe {
  bool index = false;  ///< an articulating head's angles (else the one fixed probe)
  double a = 0, b = 0;  ///< degrees
  std::string key() const { return index ? num(a) + "," + num(b) : std::string(); }
};

Vec3 vec(const json& j, const std::string& what) {
  if (!j.is_array() || j.size() != 3) throw InputError("", "the report's " + what + " is not a 3-vector");
  Vec3 v;
  for (int k = 0; k < 3; ++k) {
    if (!j[static_cast<std::size_t>(k)].is_number()) throw InputError("", "the report's " + what + " is not a 3-vector");
    v[k] = j[static_cast<std::size_t>(k)].get<double>();
  }
  if (!v.allFinite()) throw InputError("", "the report's " + what + " is not finite");
  return v;
}

class Labels {
 public:
  /// A DMIS label (letters, digits, '_'; at most 16 characters) from `name`, unique.
  std::string make(const std::string& name) {
    std::string base;
    for (char c : name) base += std::isalnum(static_cast<unsigned char>(c)) ? static_cast<char>(std::toupper(static_cast<unsigned char>(c))) : '_';
    if (base.empty() || !std::isalpha(static_cast<unsigned char>(base[0]))) base = "F" + base;
    base = base.substr(0, 16);
    std::string label = base;
    for (int n = 2; !used_.insert(label).second; ++n) {
      const std::string suffix = "_" + std::to_string(n);
      label = base.substr(0, 16 - suffix.size()) + suffix;
    }
    return label;
  }

 private:
  std::set<std::string> used_;
};

class DmisExporter final : public PlanExporter {
 public:
  explicit DmisExporter(const ParamValues& p)
      : file_(p.getString("file")),
        approach_(p.getDouble("approach_distance")),
        retract_(p.getDouble("retract_distance")),
        stylus_(p.getDouble("stylus_length")) {
    if (file_.empty() || file_.find('/') != std::string::npos || file_ == "." || file_ == "..")
      throw ParameterError("file", "a file name in the output folder is expected, not '" + file_ + "'");
  }

  std::vector<std::string> schemas() const override { return {"vantage.inspection/1"}; }

  std::vector<fs::path> write(const json& report, const fs::path& dir) const override {
    // A report without what the program needs (an edited or truncated file, one of another tool)
    // is an input error naming what is missing, not a JSON library exception (found by the
    // conformance kit's export suite).
    try {
      return writeProgram(report, dir);
    } catch (const json::exception& e) {
      std::string what = e.what();
      if (const auto at = what.find("] "); at != std::string::npos) what = what.substr(at + 2);
      throw InputError("", "the report is not a vantage.inspection/1 report the DMIS exporter can read (docs/report.md): " + what);
    }
  }

 private:
  std::vector<fs::path> writeProgram(const json& report, const fs::path& dir) const {
    Program dmis;
    const double scale = unitScale(report.value("units", "mm"));
    const std::string units = scale == 1.0 ? unitWord(report.value("units", "mm")) : "MM";
    const auto& probe = report.at("plugins").at("probe");
    const double radius = ballRadius(probe.value("params", json::object()));
    const json& setups = report.at("setups");
    const json& pips = report.at("pips");
    std::string title = fs::path(report.value("config_file", "plan")).stem().string();

    dmis.comment("DMIS program written by Vantage " + report.value("vantage_version", "") + " (" + pluginName() +
                 " " + pluginVersion() + ")");
    dmis.comment("plan of " + report.value("config_file", "?") + ": " + std::to_string(setups.size()) + " setups, " +
                 std::to_string(pips.size()) + " PIPs");
    dmis.comment("nominals are surface points with their outward normals in part coordinates (the CMM compensates "
                 "the ball); GOTO positions are ball centres; the moves are the report's sequence (each PTMEAS starts at its "
                 "approach point)");
    dmis.statement("DMISMN/'" + text(title) + "',05.3");
    dmis.statement("UNITS/" + units + ",ANGDEC");
    dmis.statement("MODE/PROG,MAN");
    dmis.statement("SNSET/APPRCH," + num(approach_ * scale));
    dmis.statement("SNSET/RETRCT," + num(retract_ * scale));
    double approachNow = approach_ * scale, retractNow = retract_ * scale;

    // How the part lies in each setup, and the probe each PIP uses there.
    std::vector<SetupTurn> turns;
    for (std::size_t s = 0; s < setups.size(); ++s)
      turns.push_back(setupTurn(vec(setups[s].at("direction"), "setups[" + std::to_string(s) + "].direction").normalized()));
    std::vector<MachineProbe> probes;
    for (std::size_t p = 0; p < pips.size(); ++p) {
      const json& pip = pips[p];
      MachineProbe m;
      if (pip.contains("head_angles") && pip["head_angles"].is_array()) {
        const std::size_t setup = pip.at("setup").get<std::size_t>();
        if (setup < 1 || setup > setups.size())
          throw InputError("", "the report's pips[" + std::to_string(p) + "].setup " + std::to_string(setup) + " is not a setup");
        const Vec3 tip = turns[setup - 1].r * vec(pip.at("tip_direction"), "pips[" + std::to_string(p) + "].tip_direction").normalized();
        m.index = true;
        m.a = pip["head_angles"][0].get<double>();
        m.b = std::hypot(tip.x(), tip.y()) > 1e-9 ? std::atan2(tip.y(), tip.x()) * 180 / M_PI : 0.0;
        if (num(m.b) == "-180.0000") m.b = 180;  // one sensor for the one direction
      }
      probes.push_back(m);
    }

    // Sensors: one per head-angle pair on the machine (articulating head), or the one straight probe.
    std::map<std::string, std::string> sensorByKey;  // key: the machine angles' text, or "" for a fixed probe
    std::vector<std::string> sensorOf;                // by PIP: its sensor's label
    Labels sensorLabels;
    for (std::size_t p = 0; p < pips.size(); ++p) {
      const json& pip = pips[p];
      const MachineProbe& m = probes[p];
      if (const auto known = sensorByKey.find(m.key()); known != sensorByKey.end()) {
        sensorOf.push_back(known->second);
        continue;
      }
      const double length = (pip.contains("tip_length") && pip["tip_length"].is_number() ? pip["tip_length"].get<double>() : stylus_) * scale;
      std::string label, definition;
      if (!m.index) {
        label = sensorLabels.make("PROBE");
        definition = "SNSDEF/PROBE,FIXED,CART,0,0," + num(-length) + ",0,0,-1," + num(2 * radius * scale);
      } else {
        label = sensorLabels.make("A" + num(m.a, 1) + "B" + num(m.b, 1));
        definition = "SNSDEF/PROBE,INDEX,POL," + num(m.a) + "," + num(m.b) + ",0,0,-1," + num(length) + "," + num(2 * radius * scale);
      }
      sensorByKey[m.key()] = label;
      sensorOf.push_back(label);
      dmis.statement("S(" + label + ")=" + definition);
    }

    // Features that are not measured, for the reader of the program.
    for (const auto& f : report.value("inaccessible", json::array()))
      dmis.comment("not measured: " + f.value("feature", std::string("?")) + " (" + f.value("reason", std::string("inaccessible")) + ")");

    Labels featureLabels;
    std::string current;
    for (std::size_t s = 0; s < setups.size(); ++s) {
      const SetupTurn& turn = turns[s];
      const Vec3& up = turn.up;
      const std::string setupLabel = "SETUP" + std::to_string(s + 1);
      dmis.comment("setup " + std::to_string(s + 1) + " of " + std::to_string(setups.size()) + ": direction (" + num(up.x()) +
                   ", " + num(up.y()) + ", " + num(up.z()) + ") of the part up the ram, its x axis along (" +
                   num(turn.r(0, 0)) + ", " + num(turn.r(1, 0)) + ", " + num(turn.r(2, 0)) + ") of the machine");
      dmis.statement("TEXT/OPER,'SETUP " + std::to_string(s + 1) + ": PART DIRECTION " + num(up.x(), 3) + " " + num(up.y(), 3) + " " +
                     num(up.z(), 3) + " UP'");
      const json* alignment = setups[s].contains("alignment") && setups[s]["alignment"].is_object() ? &setups[s]["alignment"] : nullptr;
      const json* seq = sequenceOf(report, s);
      if (seq && alignment && alignment->value("kind", std::string()) == "datums") {
        writeDatumAlignment(dmis, sensorOf, pips, *alignment, s, scale, current);
      } else {
        if (alignment && alignment->contains("reason"))
          dmis.comment("operator alignment: " + alignment->value("reason", std::string()) +
                       "; the operator sets up the part coordinate system turned as below");
        dmis.statement("D(" + setupLabel + "Z)=ROTATE/ZAXIS," + num(turn.phiDeg));
        dmis.statement("D(" + setupLabel + "X)=ROTATE/XAXIS," + num(turn.thetaDeg));
        dmis.statement("D(" + setupLabel + ")=ROTATE/ZAXIS," + num(turn.phiDeg));
      }
      if (seq) {
        std::map<std::pair<std::size_t, std::size_t>, std::string> measured;  // (PIP, point) -> its label
        writeSequence(dmis, featureLabels, sensorOf, probes, pips, *seq, scale, approachNow, retractNow, current, measured);
        writeConstructions(dmis, featureLabels, report, pips, s, scale, measured);
        continue;
      }
      for (std::size_t p = 0; p < pips.size(); ++p) {
        const json& pip = pips[p];
        if (pip.at("setup").get<std::size_t>() != s + 1) continue;  // setup numbers count from 1
        const std::string where = "pips[" + std::to_string(p) + "]";
        const std::string& sensor = sensorOf[p];
        dmis.comment("PIP " + std::to_string(p + 1) + ": feature " + pip.at("feature").get<std::string>() +
                     (probes[p].index ? ", head A " + num(probes[p].a, 1) + " B " + num(probes[p].b, 1) : std::string()));
        if (sensor != current) {
          dmis.statement("SNSLCT/S(" + sensor + ")");
          current = sensor;
        }
        const Vec3 tip = vec(pip.at("tip_direction"), where + ".tip_direction").normalized();
        if (pip.contains("probing") && pip["probing"].is_array()) {
          writeProbing(dmis, featureLabels, pip, where, scale, approachNow, retractNow);
          continue;
        }
        const json& points = pip.at("points");
        const json* approaches = nullptr;
        if (pip.contains("approach") && pip["approach"].is_object() && pip["approach"].contains("points"))
          approaches = &pip["approach"]["points"];
        for (std::size_t k = 0; k < points.size(); ++k) {
          const Vec3 x = vec(points[k], where + ".points[" + std::to_string(k) + "]") * scale;
          const std::string label = featureLabels.make(pip.at("feature").get<std::string>() + "_" + std::to_string(k + 1));
          const std::string at = xyz(x) + "," + xyz(tip);
          dmis.statement("F(" + label + ")=FEAT/POINT,CART," + at);
          dmis.statement("MEAS/POINT,F(" + label + "),1");
          std::vector<Vec3> in, out;
          if (approaches && k < approaches->size() && (*approaches)[k].contains("path") && (*approaches)[k]["path"].size() >= 2) {
            const json& path = (*approaches)[k]["path"];
            for (std::size_t w = 0; w + 1 < path.size(); ++w) in.push_back(vec(path[w], where + ".approach.points[].path") * scale);
            const json& back = (*approaches)[k].value("retract", json::array());
            for (std::size_t w = 1; w < back.size(); ++w) out.push_back(vec(back[w], where + ".approach.points[].retract") * scale);
          } else {
            in.push_back(x + approach_ * scale * tip);
          }
          if (out.empty()) out.push_back(x + retract_ * scale * tip);
          for (const auto& w : in) goTo(dmis, w);
          dmis.statement("PTMEAS/CART," + at);
          for (const auto& w : out) goTo(dmis, w);
          dmis.statement("ENDMES");
        }
      }
    }
    dmis.statement("ENDFIL");

    const fs::path file = dir / file_;
    writeFileAtomically(file, dmis.text());
    return {file};
  }

  /// Setup `s`'s sequence in the report (docs/report.md, `sequence`), or null for a report
  /// without one (an earlier version's: its PIPs are written in order).
  static const json* sequenceOf(const json& report, std::size_t s) {
    if (!report.contains("sequence") || !report["sequence"].is_object()) return nullptr;
    const json& sequence = report["sequence"];
    if (!sequence.contains("setups") || !sequence["setups"].is_array()) return nullptr;
    for (const auto& seq : sequence["setups"])
      if (seq.is_object() && seq.value("setup", std::size_t{0}) == s + 1) return &seq;
    return nullptr;
  }

  /// One setup's sequence: every move's waypoints as GOTOs (the probe stops at each), every
  /// touch as a point feature measured from its approach point, every head index as the
  /// selection of the next sensor.
  static void writeSequence(Program& dmis, Labels& labels, const std::vector<std::string>& sensorOf,
                            const std::vector<MachineProbe>& probes, const json& pips,
                            const json& seq, double scale, double& approachNow, double& retractNow, std::string& current,
                            std::map<std::pair<std::size_t, std::size_t>, std::string>& measured) {
    const std::string where = "sequence.setups[" + std::to_string(seq.value("setup", 0)) + "]";
    bool placed = false;  // where the probe is, once the first move of the setup put it somewhere
    current.clear();      // each setup selects its sensor: the operator may have changed the probe
    const json& moves = seq.at("moves");
    for (std::size_t k = 0; k < moves.size(); ++k) {
      const json& m = moves[k];
      const std::string at = where + ".moves[" + std::to_string(k) + "]";
      const std::string kind = m.at("kind").get<std::string>();
      const std::size_t p = m.at("pip").get<std::size_t>();
      if (p < 1 || p > pips.size()) throw InputError("", "the report's " + at + ".pip " + std::to_string(p) + " is not a PIP");
      const json& pip = pips[p - 1];
      const std::string& sensor = sensorOf[p - 1];
      if (sensor != current && (kind == "index" || !placed)) {
        if (kind == "index") dmis.comment("head index to A " + num(probes[p - 1].a, 1) + " B " + num(probes[p - 1].b, 1));
        dmis.statement("SNSLCT/S(" + sensor + ")");
        current = sensor;
      }
      if (kind == "index") {
        placed = false;  // the head turned about its joint: the next move starts where the ball went, said as a GOTO
        continue;
      }
      if (kind == "probe") {
        const std::size_t point = m.at("point").get<std::size_t>();
        measured[{p - 1, point}] = writePoint(dmis, labels, pip, "pips[" + std::to_string(p - 1) + "]", point, scale, approachNow, retractNow);
        continue;
      }
      if (!m.value("verified", true))
        dmis.comment("WARNING: this " + kind + " move was not verified free (" + m.value("collision", std::string("unknown")) + ")");
      const json& w = m.at("waypoints");
      for (std::size_t i = placed ? 1 : 0; i < w.size(); ++i) goTo(dmis, vec(w[i], at + ".waypoints") * scale);
      placed = true;
    }
  }

  /// One point of a PIP measured from its approach point (where the probe is): the nominal on
  /// the surface with its outward normal, the approach distance planned for the point.
  static std::string writePoint(Program& dmis, Labels& labels, const json& pip, const std::string& where, std::size_t k, double scale,
                                double& approachNow, double& retractNow) {
    const Vec3 tip = vec(pip.at("tip_direction"), where + ".tip_direction").normalized();
    const std::string at = where + ".probing[" + std::to_string(k) + "]";
    const json& m = pip.at("probing").at(k);
    const Vec3 surface = vec(m.at("surface"), at + ".surface") * scale;
    const bool known = m.contains("normal") && m["normal"].is_array();
    const Vec3 normal = known ? vec(m["normal"], at + ".normal").normalized() : tip;
    const double distance = m.at("approach_distance").get<double>() * scale;
    if (!std::isfinite(distance) || distance <= 0) throw InputError("", "the report's " + at + ".approach_distance is not a distance");
    if (!m.value("verified", false))
      dmis.comment("WARNING: point " + std::to_string(k + 1) + " of " + pip.at("feature").get<std::string>() +
                   ": its moves were not verified free (" + m.value("collision", std::string("unknown")) + ")");
    const std::string label = labels.make(pip.at("feature").get<std::string>() + "_" + std::to_string(k + 1));
    const std::string nominal = xyz(surface) + "," + xyz(normal);
    if (std::abs(distance - approachNow) > 5e-5) {
      dmis.statement("SNSET/APPRCH," + num(distance));
      approachNow = distance;
    }
    if (std::abs(distance - retractNow) > 5e-5) {
      dmis.statement("SNSET/RETRCT," + num(distance));
      retractNow = distance;
    }
    dmis.statement("F(" + label + ")=FEAT/POINT,CART," + nominal);
    dmis.statement("MEAS/POINT,F(" + label + "),1");
    dmis.statement("PTMEAS/CART," + nominal);
    dmis.statement("ENDMES");
    return label;
  }

  /// A PIP's points from its probing moves (docs/report.md), for a report without a sequence:
  /// each point from the clearance plane down to its approach point, measured, and back up.
  static void writeProbing(Program& dmis, Labels& labels, const json& pip, const std::string& where, double scale,
                           double& approachNow, double& retractNow) {
    const json& moves = pip.at("probing");
    for (std::size_t k = 0; k < moves.size(); ++k) {
      const json& m = moves[k];
      const std::string at = where + ".probing[" + std::to_string(k) + "]";
      const Vec3 approach = vec(m.at("approach"), at + ".approach") * scale;
      const Vec3 clear = vec(m.at("clear"), at + ".clear") * scale;
      std::vector<Vec3> exit;  // a bent stylus backs out along itself before rising
      if (m.contains("exit") && m["exit"].is_array())
        for (std::size_t w = 0; w < m["exit"].size(); ++w) exit.push_back(vec(m["exit"][w], at + ".exit") * scale);
      goTo(dmis, clear);
      for (auto w = exit.rbegin(); w != exit.rend(); ++w) goTo(dmis, *w);
      goTo(dmis, approach);
      writePoint(dmis, labels, pip, where, k, scale, approachNow, retractNow);
      for (const auto& w : exit) goTo(dmis, w);
      goTo(dmis, clear);
    }
  }

  /// A setup's part coordinate system from its three datum planes (docs/plugins.md, `dmis`):
  /// each plane probed by hand at three of its planned points (MODE/MAN), defined as a datum,
  /// the datum system set from them (the primary's normal the first axis and its plane that
  /// axis's origin, the secondary's the second, the tertiary's plane the third origin), turned
  /// half a turn where the datums' normals point down their axes, and moved to the part's origin.
  static void writeDatumAlignment(Program& dmis, const std::vector<std::string>& sensorOf, const json& pips,
                                  const json& alignment, std::size_t s, double scale, std::string& current) {
    const std::string where = "setups[" + std::to_string(s) + "].alignment";
    const json& datums = alignment.at("datums");
    if (!datums.is_array() || datums.size() != 3) throw InputError("", "the report's " + where + " does not hold three datums");
    const std::string prefix = "S" + std::to_string(s + 1) + "_";
    std::string names;
    for (const auto& d : datums) names += (names.empty() ? "" : ", ") + d.at("label").get<std::string>() + " " + d.at("feature").get<std::string>();
    dmis.comment("alignment of setup " + std::to_string(s + 1) + " by datum planes " + names +
                 " (primary, secondary, tertiary): each probed by hand at three of its planned points");
    dmis.statement("MODE/MAN");
    dmis.statement("TEXT/OPER,'SETUP " + std::to_string(s + 1) + ": PROBE EACH DATUM PLANE BY HAND AT THE 3 POINTS GIVEN'");
    std::array<int, 3> axis{}, sense{};
    Vec3 origin = Vec3::Zero();
    std::string datset;
    for (std::size_t i = 0; i < 3; ++i) {
      const json& d = datums[i];
      const std::string at = where + ".datums[" + std::to_string(i) + "]";
      const std::string label = text(d.at("label").get<std::string>(), 2);
      const std::string a = d.at("axis").get<std::string>();
      if (a != "x" && a != "y" && a != "z") throw InputError("", "the report's " + at + ".axis is not x, y or z");
      axis[i] = a[0] - 'x';
      sense[i] = d.at("sense").get<int>() < 0 ? -1 : 1;
      for (std::size_t j = 0; j < i; ++j)
        if (axis[j] == axis[i]) throw InputError("", "the report's " + at + " repeats the axis of an earlier datum");
      origin[axis[i]] = d.at("offset").get<double>() * scale;
      const std::size_t p = d.at("pip").get<std::size_t>();
      if (p < 1 || p > pips.size()) throw InputError("", "the report's " + at + ".pip is not a PIP");
      const json& pip = pips[p - 1];
      const std::string& sensor = sensorOf[p - 1];
      if (sensor != current) {
        dmis.statement("SNSLCT/S(" + sensor + ")");
        current = sensor;
      }
      Vec3 normal = Vec3::Zero();
      normal[axis[i]] = sense[i];
      std::vector<Vec3> hits;
      for (const auto& k : d.at("points")) hits.push_back(vec(pip.at("probing").at(k.get<std::size_t>()).at("surface"), at + ".points") * scale);
      if (hits.size() != 3) throw InputError("", "the report's " + at + ".points are not three");
      const Vec3 centre = (hits[0] + hits[1] + hits[2]) / 3.0;
      const std::string feature = prefix + "DATUM_" + label;
      dmis.statement("F(" + feature + ")=FEAT/PLANE,CART," + xyz(centre) + "," + xyz(normal));
      dmis.statement("MEAS/PLANE,F(" + feature + "),3");
      for (const auto& h : hits) dmis.statement("PTMEAS/CART," + xyz(h) + "," + xyz(normal));
      dmis.statement("ENDMES");
      dmis.statement("DATDEF/FA(" + feature + "),DAT(" + label + ")");
      const std::string letter(1, static_cast<char>('X' + axis[i]));
      datset += (datset.empty() ? "" : ",") + std::string("DAT(") + label + ")" + (i < 2 ? "," + letter + "DIR" : "") + "," + letter + "ORIG";
    }
    dmis.statement("D(" + prefix + "DATUMS)=DATSET/" + datset);
    // The datum system's axes are the part's, each along or against it: the third axis's sense
    // makes the system right-handed. Two against: half a turn about the one along.
    std::array<int, 3> along{};
    along[static_cast<std::size_t>(axis[0])] = sense[0];
    along[static_cast<std::size_t>(axis[1])] = sense[1];
    along[static_cast<std::size_t>(axis[2])] = sense[0] * sense[1];
    if (along[0] + along[1] + along[2] != 3) {
      const int about = along[0] == 1 ? 0 : along[1] == 1 ? 1 : 2;
      dmis.statement("D(" + prefix + "TURNED)=ROTATE/" + std::string(1, static_cast<char>('X' + about)) + "AXIS,180");
    }
    dmis.statement("D(SETUP" + std::to_string(s + 1) + ")=TRANS/XORIG," + num(-origin.x()) + ",YORIG," + num(-origin.y()) + ",ZORIG," +
                   num(-origin.z()));
    dmis.statement("MODE/PROG,MAN");
    dmis.statement("RECALL/D(SETUP" + std::to_string(s + 1) + ")");
  }

  /// After a setup's points, the planes, circles and cylinders its faces are (the report's
  /// features[].geometry) constructed from their measured points by best fit: a plane from three
  /// points or more not on one line, a circle from three or more at one height of a bore or
  /// boss (an arc of at least half a turn), a cylinder from six or more; the others are said why not.
  static void writeConstructions(Program& dmis, Labels& labels, const json& report, const json& pips, std::size_t s, double scale,
                                 const std::map<std::pair<std::size_t, std::size_t>, std::string>& measured) {
    const json& features = report.value("features", json::array());
    std::map<std::string, std::vector<std::pair<std::size_t, std::size_t>>> byFeature;  // by PIP and point
    std::vector<std::string> order;
    for (const auto& [key, label] : measured) {
      const json& pip = pips[key.first];
      if (pip.at("setup").get<std::size_t>() != s + 1) continue;
      const std::string name = pip.at("feature").get<std::string>();
      if (!byFeature.count(name)) order.push_back(name);
      byFeature[name].push_back(key);
    }
    for (const auto& name : order) {
      const json* geometry = nullptr;
      for (const auto& f : features)
        if (f.value("name", std::string()) == name && f.contains("geometry") && f["geometry"].is_object()) geometry = &f["geometry"];
      if (!geometry) continue;
      const std::string kind = geometry->value("type", std::string());
      const std::string where = "the report's geometry of " + name;
      std::string list;  // ",FA(point),..." of the feature's measured points
      std::vector<Vec3> at;
      for (const auto& key : byFeature[name]) {
        list += ",FA(" + measured.at(key) + ")";
        at.push_back(vec(pips[key.first].at("probing").at(key.second).at("surface"), where) * scale);
      }
      const Vec3 point = vec(geometry->at("point"), where + ".point") * scale;
      if (kind == "plane") {
        const Vec3 n = vec(geometry->at("normal"), where + ".normal").normalized();
        double spread = 0;
        for (std::size_t i = 0; i < at.size(); ++i)
          for (std::size_t j = i + 1; j < at.size(); ++j)
            for (std::size_t k = j + 1; k < at.size(); ++k) spread = std::max(spread, (at[j] - at[i]).cross(at[k] - at[i]).norm());
        if (at.size() < 3 || !(spread > 1e-9)) {
          dmis.comment(name + ": a plane, but its " + std::to_string(at.size()) + " points do not span one: measured as points");
          continue;
        }
        const std::string label = labels.make(name);
        dmis.statement("F(" + label + ")=FEAT/PLANE,CART," + xyz(point) + "," + xyz(n));
        dmis.statement("CONST/PLANE,F(" + label + "),BF" + list);
        continue;
      }
      if (kind != "cylinder") continue;
      const Vec3 axis = vec(geometry->at("axis"), where + ".axis").normalized();
      const double radius = geometry->at("radius").get<double>() * scale, arc = geometry->value("arc_deg", 0.0);
      const std::string side = geometry->value("inner", false) ? "INNER" : "OUTER";
      if (arc < 180 - 1e-6) {
        dmis.comment(name + ": an arc of " + num(arc, 1) + " degrees of a cylinder, less than half a turn: measured as points");
        continue;
      }
      double lo = INFINITY, hi = -INFINITY;
      for (const auto& x : at) {
        lo = std::min(lo, (x - point).dot(axis));
        hi = std::max(hi, (x - point).dot(axis));
      }
      const double length = geometry->value("length", 0.0) * scale;
      const bool circle = at.size() >= 3 && hi - lo <= std::max(1e-3 * length, 1e-6);
      const std::string label = circle || at.size() >= 6 ? labels.make(name) : std::string();
      if (circle) {
        const Vec3 centre = point + 0.5 * (lo + hi) * axis;
        dmis.statement("F(" + label + ")=FEAT/CIRCLE," + side + ",CART," + xyz(centre) + "," + xyz(axis) + "," + num(2 * radius));
        dmis.statement("CONST/CIRCLE,F(" + label + "),BF" + list);
      } else if (at.size() >= 6) {
        dmis.statement("F(" + label + ")=FEAT/CYLNDR," + side + ",CART," + xyz(point) + "," + xyz(axis) + "," + num(2 * radius));
        dmis.statement("CONST/CYLNDR,F(" + label + "),BF" + list);
      } else {
        dmis.comment(name + ": a cylinder of diameter " + num(2 * radius) + ", but " + std::to_string(at.size()) +
                     " points at more than one height, fewer than the 6 a cylinder takes: measured as points");
      }
    }
  }

  static double ballRadius(const json& params) {
    // The stylus ball: a bent probe's ball_radius, a straight probe's offset (the tip centre's
    // distance off the surface); a straight probe's radius is its shaft's, not the ball's.
    for (const char* k : {"ball_radius", "offset"})
      if (params.contains(k) && params[k].is_number()) return params[k].get<double>();
    return 0;
  }
  static double unitScale(const std::string& u) { return u == "um" ? 1e-3 : 1.0; }
  static std::string unitWord(const std::string& u) {
    if (u == "mm") return "MM";
    if (u == "cm") return "CM";
    if (u == "m") return "METER";
    if (u == "in" || u == "inch") return "INCH";
    throw InputError("", "the report's units '" + u + "' have no DMIS name");
  }

  std::string file_;
  double approach_, retract_, stylus_;
};

}  // namespace

VANTAGE_PLUGINS("dmis",
    factoryOf<PlanExporter>(
        "dmis", "1.0.0",
        "The inspection plan as a DMIS (ANSI/ISO 22093) program: sensors with head angles, per setup a "
        "datum (or operator) alignment, the sequence's moves and points, and the faces' planes, circles "
        "and cylinders constructed from their points.",
        {ParamSpec::text("file", "plan.dmi", "name of the program in the output folder"),
         ParamSpec::real("approach_distance", 5.0, 0.0, 1e6,
                         "start of the straight approach along the tip direction, and SNSET/APPRCH, when the "
                         "report has no verified path"),
         ParamSpec::real("retract_distance", 5.0, 0.0, 1e6, "retract along the tip direction, and SNSET/RETRCT"),
         ParamSpec::real("stylus_length", 50.0, 0.0, 1e6,
                         "stylus length in the sensor definition when the probe is a half-line (no tip_length)")},
        [](const ParamValues& p) { return new DmisExporter(p); }))

}  // namespace vantage::plugins
