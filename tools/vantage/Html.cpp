// report.html: the report as one self-contained page, for people. Everything it shows comes from
// report.json and the PNG files beside it (embedded as data: URIs); nothing is fetched.
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "Job.h"
#include "Viewer.h"
#include "vantage/Files.h"
#include "vantage/CubeMap.h"
#include "vantage/Error.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace vantage::app {

std::string htmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

namespace {

std::string esc(const std::string& s) { return htmlEscape(s); }

std::string fmt(const json& v, int precision = 3) {
  if (v.is_null()) return "–";
  if (v.is_number_float()) {
    std::ostringstream os;
    os << std::setprecision(precision) << std::fixed << v.get<double>();
    return os.str();
  }
  if (v.is_number() || v.is_boolean()) return v.dump();
  if (v.is_string()) return esc(v.get<std::string>());
  if (v.is_array()) {
    std::string out;
    for (const auto& x : v) out += (out.empty() ? "" : ", ") + fmt(x, precision);
    return v.size() == 3 && v[0].is_number() ? "(" + out + ")" : out;
  }
  return esc(v.dump());
}

std::string swatch(int setup) {
  const auto c = setupColour(setup);
  std::ostringstream os;
  os << "<span class=\"swatch\" style=\"background:rgb(" << int(c[0]) << "," << int(c[1]) << "," << int(c[2]) << ")\"></span>";
  return os.str();
}

/// A PNG beside the report as a data: URI, or empty when the file is not there.
std::string dataUri(const fs::path& dir, const std::string& relative) {
  std::ifstream in(dir / relative, std::ios::binary);
  if (!in) return {};
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return "data:image/png;base64," + base64Encode(bytes);
}

std::string image(const fs::path& dir, const json& relative, const std::string& alt) {
  if (!relative.is_string()) return {};
  const std::string uri = dataUri(dir, relative.get<std::string>());
  if (uri.empty()) return {};
  return "<img src=\"" + uri + "\" alt=\"" + esc(alt) + "\" title=\"" + esc(alt) + "\">";
}

class Page {
 public:
  void section(const std::string& id, const std::string& title) {
    close();
    html_ << "<section id=\"" << id << "\"><h2>" << esc(title) << "</h2>\n";
    open_ = true;
  }
  void raw(const std::string& s) { html_ << s << "\n"; }
  void table(const std::vector<std::string>& head, const std::vector<std::vector<std::string>>& rows) {
    html_ << "<table><thead><tr>";
    for (const auto& h : head) html_ << "<th>" << esc(h) << "</th>";
    html_ << "</tr></thead><tbody>\n";
    for (const auto& r : rows) {
      html_ << "<tr>";
      for (const auto& c : r) html_ << "<td>" << c << "</td>";
      html_ << "</tr>\n";
    }
    html_ << "</tbody></table>\n";
  }
  std::string finish(const std::string& title, const std::vector<std::string>& sections) {
    close();
    std::string ids;
    for (const auto& s : sections) ids += (ids.empty() ? "'" : ",'") + s + "'";
    std::ostringstream page;
    page << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>" << esc(title) << "</title>\n"
         << "<style>body{font:14px/1.4 sans-serif;margin:2em;color:#222}h1{font-size:1.5em}"
            "table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:2px 8px;text-align:left;"
            "vertical-align:top}th{background:#f0f0f0}img{max-width:100%;margin:4px;border:1px solid #ddd}"
            ".swatch{display:inline-block;width:1em;height:1em;margin-right:.4em;vertical-align:middle;border:1px solid #888}"
            "figure{display:inline-block;margin:0 1em 1em 0}figcaption{font-size:.9em;color:#555}"
            "#vantage-view{position:relative;width:100%;max-width:1100px;height:640px;border:1px solid #ccc}"
            "#vantage-controls{margin:.3em 0}#vantage-controls>*{margin-right:1em}#vantage-info{color:#444}</style>\n"
            "</head><body>\n<h1>"
         << esc(title) << "</h1>\n<nav>";
    for (const auto& s : sections) page << "<a href=\"#" << s << "\">" << s << "</a> ";
    page << "</nav>\n" << html_.str()
         << "<script>\n"
            "// A self-check the tests read back: every section there, every picture decoded.\n"
            "window.addEventListener('load', function () {\n"
            "  var missing = [" << ids << "].filter(function (id) { return !document.getElementById(id); });\n"
            "  var imgs = Array.prototype.slice.call(document.images);\n"
            "  var bad = imgs.filter(function (i) { return !(i.complete && i.naturalWidth > 0); });\n"
            "  document.body.setAttribute('data-sections-missing', String(missing.length));\n"
            "  document.body.setAttribute('data-images', imgs.length + '/' + (imgs.length - bad.length));\n"
            "});\n</script>\n</body></html>\n";
    return page.str();
  }

 private:
  void close() {
    if (open_) html_ << "</section>\n";
    open_ = false;
  }
  std::ostringstream html_;
  bool open_ = false;
};

/// A script's text made safe inside <script>: no "</script" or "<!--" can end or confuse it
/// (in JavaScript "<\/" reads as "</" and "<\!" as "<!" wherever they can stand).
std::string scriptText(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t k = 0; k < text.size(); ++k) {
    out += text[k];
    if (text[k] != '<' || k + 1 >= text.size()) continue;
    if (text[k + 1] == '/') {
      std::string word(text.substr(k + 2, 6));
      for (auto& c : word) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      if (word == "script") out += '\\';
    } else if (text.substr(k + 1, 3) == "!--") {
      out += '\\';
    }
  }
  return out;
}

/// The 3-D view (docs/report.md, "The 3-D view"): the viewer's data as JSON (every "<" written
/// as \u003c, so that nothing in it can close the element) and the bundled script.
void view(Page& page, const json& report, const json& viewer, std::vector<std::string>& sections) {
  page.section("view", "3-D view");
  sections.push_back("view");
  const std::string_view script = viewerScript();
  if (script.empty() || viewer.is_null()) {
    page.raw(std::string("<p>No 3-D view: ") +
             (script.empty() ? "this build of vantage has none (configured with -DVANTAGE_VIEWER=OFF)."
                             : "the config leaves it out (output.viewer: false).") +
             "</p>");
    return;
  }
  json data = viewer;
  data["task"] = report.value("task", "");
  data["units"] = report.value("units", "mm");
  json palette = json::array();
  for (int s = 0; s < 10; ++s) palette.push_back(setupColour(s));
  data["colours"] = {{"setups", palette}, {"unplanned", setupColour(-1)}, {"part", {200, 200, 196}}};
  data["report"] = report;
  std::string text = data.dump();
  std::string safe;
  safe.reserve(text.size());
  for (char c : text) safe += c == '<' ? std::string("\\u003c") : std::string(1, c);
  page.raw("<div id=\"vantage-controls\"></div>\n<div id=\"vantage-view\"></div>\n<p id=\"vantage-info\">" +
           std::string(report.value("task", "") == "calibration" ? "Drag to turn, wheel to zoom, right-drag to pan; click a target or station."
                                                                  : "Drag to turn, wheel to zoom, right-drag to pan; click a feature for its cone.") +
           "</p>");
  page.raw("<script type=\"application/json\" id=\"vantage-viewer-data\">" + safe + "</script>");
  page.raw("<script>" + scriptText(script) + "</script>");
}

void inspection(Page& page, const json& r, const fs::path& dir, const json& viewer, std::vector<std::string>& sections) {
  const json& setups = r.at("setups");
  const json& features = r.at("features");
  std::size_t accessible = 0;
  for (const auto& f : features) accessible += f.value("accessible", false);
  page.section("summary", "Summary");
  sections.push_back("summary");
  page.table({"", ""}, {{"config", fmt(r.value("config_file", ""))},
                        {"features", std::to_string(features.size()) + " (" + std::to_string(accessible) + " accessible)"},
                        {"setups", std::to_string(setups.size()) + (r["cover"].value("optimal", false) ? " (proven optimal)" : "")},
                        {"PIPs", std::to_string(r.at("pips").size())},
                        {"probe", fmt(r["plugins"]["probe"]["name"])},
                        {"accessibility", fmt(r["plugins"]["accessibility"]["name"])},
                        {"set cover", fmt(r["cover"].value("solver", json())) + ", status " + fmt(r["cover"].value("status", json()))},
                        {"units", fmt(r.value("units", "mm"))},
                        {"time", fmt(r["timings_s"].value("total", json())) + " s"}});
  if (!r.value("warnings", json::array()).empty()) {
    std::string w;
    for (const auto& x : r["warnings"]) w += "<li>" + fmt(x) + "</li>";
    page.raw("<p>Warnings:</p><ul>" + w + "</ul>");
  }
  view(page, r, viewer, sections);

  page.section("features", "Features");
  sections.push_back("features");
  std::vector<std::vector<std::string>> rows;
  for (const auto& f : features) {
    const int s = f["setup"].is_number() ? f["setup"].get<int>() : -1;
    // The margin around the setup direction (straight probes), "marginal" under one pixel.
    std::string margin = "—";
    if (f.contains("margin_deg")) {
      std::ostringstream m;
      m.precision(2);
      m << std::fixed << f["margin_deg"].get<double>() << "°";
      margin = m.str() + (f.value("marginal", false) ? " <b>marginal</b>" : "");
    }
    rows.push_back({fmt(f["name"]), f.contains("face") ? fmt(f["body"]) + " face " + fmt(f["face"]) : "points",
                    std::to_string(f.at("points").size()), fmt(f["solid_angle_sr"]), f.value("accessible", false) ? "yes" : "no",
                    s >= 1 ? swatch(s - 1) + std::to_string(s) : swatch(-1) + "none", margin});
  }
  page.table({"feature", "where", "points", "GAC (sr)", "accessible", "setup", "margin"}, rows);
  if (!r.value("inaccessible", json::array()).empty()) {
    rows.clear();
    for (const auto& i : r["inaccessible"]) rows.push_back({fmt(i["feature"]), fmt(i["blocked_by"]), fmt(i["reason"])});
    page.raw("<p>Not measured:</p>");
    page.table({"feature", "blocked by", "why"}, rows);
  }

  page.section("setups", "Setups");
  sections.push_back("setups");
  rows.clear();
  for (std::size_t s = 0; s < setups.size(); ++s) {
    // How the program aligns the part: its datum planes, or the operator and why.
    std::string aligned = "–";
    if (setups[s].contains("alignment") && setups[s]["alignment"].is_object()) {
      const json& a = setups[s]["alignment"];
      if (a.value("kind", std::string()) == "datums") {
        aligned = "datums";
        for (const auto& d : a.value("datums", json::array()))
          aligned += " " + fmt(d.value("label", json())) + ": " + fmt(d.value("feature", json())) + " (" +
                     (d.value("sense", 1) < 0 ? "-" : "+") + fmt(d.value("axis", json())) + ")";
      } else {
        aligned = "operator: " + fmt(a.value("reason", json()));
      }
    }
    rows.push_back({swatch(static_cast<int>(s)) + std::to_string(s + 1), fmt(setups[s]["direction"]), fmt(setups[s]["features"]),
                    fmt(setups[s]["covers"]), aligned});
  }
  page.table({"setup", "direction up the ram", "measures", "could measure", "alignment"}, rows);
  if (r.contains("cover") && r["cover"].is_object() && r["cover"].contains("levels")) {
    // The cover's objective, level by level, and what its bounds prove.
    std::string text = "Cover objective, in order:";
    for (const auto& l : r["cover"]["levels"]) {
      const bool degrees = l["level"] == "tilt_deg" || l["level"] == "clearance_deg";
      const char* best = l["level"] == "clearance_deg" ? " (proven largest)" : " (proven least)";
      text += " " + fmt(l["level"]) + " " + (degrees ? fmt(l["value"], 1) : std::to_string(std::llround(l.value("value", 0.0)))) +
              (l.value("proven", false) ? best : " (not proven)") + ";";
    }
    text.back() = '.';
    page.raw("<p>" + text + "</p>");
  }
  if (r.contains("setups_from") && r["setups_from"].is_object()) {
    const json& from = r["setups_from"];
    std::string text = "Setup directions from: <b>" + fmt(from["from"]) + "</b>";
    if (from.contains("poses")) {
      std::size_t stable = 0;
      for (const auto& p : from["poses"]) stable += p.value("stable", false);
      text += " (" + std::to_string(stable) + " of " + std::to_string(from["poses"].size()) +
              " resting poses stable, the centre of mass at least " + fmt(from["margin"]) + " inside the support)";
    }
    text += "; stylus at most " + fmt(from["max_probe_angle_deg"]) + "° off the surface normal.";
    page.raw("<p>" + text + "</p>");
  }

  page.section("pips", "Probe orientations (PIPs)");
  sections.push_back("pips");
  rows.clear();
  for (const auto& p : r.at("pips")) {
    std::string approach = "–";
    if (p.contains("approach") && p["approach"].is_object()) approach = fmt(p["approach"]["status"]) + " (" + fmt(p["approach"]["planner"]) + ")";
    std::string moves = "–";
    if (p.contains("probing") && p["probing"].is_array()) {
      std::size_t free = 0;
      for (const auto& m : p["probing"]) free += m.value("verified", false);
      moves = std::to_string(free) + " of " + std::to_string(p["probing"].size()) + " free";
      if (free < p["probing"].size()) moves = "<b>" + moves + "</b>";
    }
    rows.push_back({fmt(p["feature"]), std::to_string(p.at("setup").get<int>()), fmt(p["tip_direction"]), fmt(p["head_angles"], 1),
                    std::to_string(p.at("points").size()), p.contains("probing_angle_deg") ? fmt(p["probing_angle_deg"], 1) + "°" : "–",
                    moves, approach});
  }
  page.table({"feature", "setup", "tip direction", "head angles (A, B)", "points", "probing angle", "moves", "approach"}, rows);

  if (r.contains("sequence") && r["sequence"].is_object() && r.contains("cycle_time_s")) {
    page.section("sequence", "Sequence and cycle time");
    sections.push_back("sequence");
    const json& c = r["cycle_time_s"];
    page.raw("<p>Estimated cycle time <b>" + fmt(c["total"], 1) + " s</b>: setup changes " + fmt(c["setup_changes"], 1) +
             " s, head indexes " + fmt(c["index_changes"], 1) + " s, moves " + fmt(c["moves"], 1) + " s, probing " +
             fmt(c["probing"], 1) + " s (sequence " + fmt(r["sequence"]["method"]) + ").</p>");
    rows.clear();
    for (const auto& s : r["sequence"].value("setups", json::array())) {
      std::size_t unverified = 0;
      for (const auto& m : s.value("moves", json::array())) unverified += !m.value("verified", true);
      rows.push_back({std::to_string(s.value("setup", 0)), std::to_string(s.value("points", 0)), fmt(s["seconds"], 1),
                      std::to_string(s.value("index_changes", 0)), fmt(s["lower_bound_s"], 1),
                      s.value("optimal", false) ? "optimal" : fmt(100.0 * s.value("gap", 0.0), 1) + " %", fmt(s["solver"]),
                      unverified ? "<b>" + std::to_string(unverified) + " not verified</b>" : "all free"});
    }
    page.table({"setup", "points", "seconds", "head indexes", "lower bound (s)", "gap", "solver", "moves"}, rows);
  }

  page.section("pictures", "Pictures");
  sections.push_back("pictures");
  if (r.contains("pictures") && r["pictures"].contains("plan")) {
    std::string legend;
    for (std::size_t s = 0; s < setups.size(); ++s) legend += swatch(static_cast<int>(s)) + "setup " + std::to_string(s + 1) + " ";
    legend += swatch(-1) + "not measured";
    page.raw("<figure>" + image(dir, r["pictures"]["plan"], "the part from above, features coloured by setup") +
             image(dir, r["pictures"].value("plan_below", json()), "the part from below, features coloured by setup") +
             "<figcaption>The part from above and from below, each face feature in the colour of its setup: " + legend +
             "</figcaption></figure>");
  }
  for (const auto& f : features) {
    if (!f.contains("image")) continue;
    page.raw("<figure>" + image(dir, f["image"], f["name"].get<std::string>() + " GAC (cube map)") +
             image(dir, f.value("map_image", json()), f["name"].get<std::string>() + " GAC (map)") +
             image(dir, f.value("sphere_image", json()), f["name"].get<std::string>() + " GAC (sphere)") + "<figcaption>" +
             fmt(f["name"]) + ": free directions green, the setup direction red (cube map, longitude–latitude map, sphere)" +
             "</figcaption></figure>");
  }
}

void calibration(Page& page, const json& r, const fs::path& dir, const json& viewer, std::vector<std::string>& sections) {
  const json& targets = r.at("targets");
  const json& stations = r.at("stations");
  const json un = r.value("uncertainty", json::object());
  page.section("summary", "Summary");
  sections.push_back("summary");
  page.table({"", ""}, {{"config", fmt(r.value("config_file", ""))},
                        {"targets", std::to_string(targets.size()) + " (" + std::to_string(r.value("unseen", json::array()).size()) + " unseen)"},
                        {"stations", std::to_string(stations.size()) + (r["cover"].value("optimal", false) ? " (proven optimal)" : "")},
                        {"observation positions", std::to_string(r.value("observation_positions", json::array()).size())},
                        {"visibility", fmt(r["plugins"]["visibility"]["name"])},
                        {"worst target uncertainty (k = 2)",
                         fmt(un.value("worst", json())) + " from its station, " +
                             fmt(un.value("network_worst", json())) + " in the network" +
                             (un.value("minimized", false)
                                  ? std::string(un.value("proven", false) ? " (minimised, proven)" : " (minimised)")
                                  : std::string())},
                        {"time", fmt(r["timings_s"].value("total", json())) + " s"}});
  view(page, r, viewer, sections);
  page.section("stations", "Stations");
  sections.push_back("stations");
  std::vector<std::vector<std::string>> rows;
  for (std::size_t s = 0; s < stations.size(); ++s)
    rows.push_back({std::to_string(s + 1), fmt(stations[s]["point"]), fmt(stations[s]["targets"]), fmt(stations[s]["sees"])});
  page.table({"station", "position", "measures", "sees"}, rows);
  const json& reg = r["cover"].value("registration", json::object());
  if (reg.value("required", false)) {
    page.section("network", "Network");
    sections.push_back("network");
    page.raw("<p>Two stations are linked when they share at least " + fmt(reg["shared_points"]) +
             " reference points off one line; the stations " +
             (reg.value("connected", false) ? std::string("form one network") : std::string("do <b>not</b> form one network")) +
             ".</p>");
    rows.clear();
    for (const auto& l : reg.value("links", json::array()))
      rows.push_back({std::to_string(l["stations"][0].get<int>() + 1) + " – " + std::to_string(l["stations"][1].get<int>() + 1),
                      std::to_string(l["shared"].size()), fmt(l["shared"])});
    page.table({"link", "shared points", "reference points"}, rows);
  }
  page.section("coverage", "Targets and coverage");
  sections.push_back("coverage");
  rows.clear();
  for (const auto& t : targets)
    rows.push_back({fmt(t["name"]), fmt(t["point"]), std::to_string(t.value("seen_from", 0)),
                    t["station"].is_number() ? std::to_string(t["station"].get<int>() + 1) : "none",
                    fmt(t.value("uncertainty", json())), fmt(t.value("network_uncertainty", json()))});
  page.table({"target", "point", "seen from (positions)", "station", "U (k = 2), station", "U (k = 2), network"}, rows);
  const json unseen = r.value("unseen", json::array());
  if (!unseen.empty()) {
    // Why a target no position sees is unseen, and what blocks it.
    page.section("unseen", "Unseen targets");
    sections.push_back("unseen");
    rows.clear();
    for (const auto& u : unseen) {
      std::string blockers;
      for (const auto& b : u.value("blocked_by", json::array()))
        blockers += (blockers.empty() ? "" : ", ") + b.value("body", std::string()) + " (" + std::to_string(b.value("sight_lines", 0)) + ")";
      rows.push_back({fmt(u["name"]), fmt(u["reason"]), std::to_string(u.value("admissible_positions", 0)),
                      blockers.empty() ? "—" : blockers});
    }
    page.table({"target", "why", "admissible positions", "blocked by (sight lines of those examined)"}, rows);
  }
  page.section("pictures", "Pictures");
  sections.push_back("pictures");
  page.raw("<figure>" + image(dir, json("top.png"), "the cell from above") +
           "<figcaption>The cell from above: stations red (ringed by the tracker's body where it has one), targets green, "
           "reference points orange, links between stations thick red, lines of sight blue</figcaption></figure>");
  for (const auto& t : targets) {
    const std::string rel = "targets/" + fileStem(t["name"].get<std::string>()) + ".png";
    const std::string img = image(dir, json(rel), t["name"].get<std::string>() + " screen space");
    if (!img.empty()) page.raw("<figure>" + img + "<figcaption>" + fmt(t["name"]) + ": screen space</figcaption></figure>");
  }
}

}  // namespace

void writeHtmlReport(const fs::path& outDir, const json& report, const json& viewer) {
  Page page;
  std::vector<std::string> sections;
  const std::string task = report.value("task", "");
  if (task == "calibration") calibration(page, report, outDir, viewer, sections);
  else inspection(page, report, outDir, viewer, sections);
  const std::string title = "Vantage " + task + " report: " + fs::path(report.value("config_file", "")).filename().string();
  const fs::path file = outDir / "report.html";
  writeFileAtomically(file, page.finish(title, sections));
}

}  // namespace vantage::app
