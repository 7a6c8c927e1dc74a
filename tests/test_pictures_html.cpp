// The pictures and report.html: PNGs of the expected size with the part where the part is and
// the cone's share of the sphere where the report says; the HTML page self-contained, every
// section there, and, in a headless Chromium, loaded with every picture decoded and no console
// message.
#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <cstdlib>
#include <regex>
#include <set>

#include "support/Run.h"
#include "support/TempConfig.h"
#include "vantage/CubeMap.h"

using namespace vantage;
using namespace vantage::test;

namespace {

struct Picture {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
  std::array<int, 3> at(int x, int y) const {
    const std::size_t i = 3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x));
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
  bool white(int x, int y) const { return at(x, y) == std::array<int, 3>{255, 255, 255}; }
};

Picture readPng(const std::filesystem::path& file) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  Picture p;
  if (!png_image_begin_read_from_file(&image, file.c_str())) {
    ADD_FAILURE() << file << ": " << image.message;
    return p;
  }
  image.format = PNG_FORMAT_RGB;
  p.width = static_cast<int>(image.width);
  p.height = static_cast<int>(image.height);
  p.rgb.resize(PNG_IMAGE_SIZE(image));
  EXPECT_TRUE(png_image_finish_read(&image, nullptr, p.rgb.data(), 0, nullptr)) << image.message;
  return p;
}

std::filesystem::path chromium() {
  for (const char* c : {"/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome"})
    if (std::filesystem::exists(c)) return c;
  return {};
}

/// The page's self-check after load, as the DOM says it, and every console line Chromium logged.
struct BrowserCheck {
  std::string body, console;
};
BrowserCheck openInChromium(const std::filesystem::path& page, const TempDir& dir) {
  const auto err = dir.path() / "chromium.err";
  // WebGL (the 3-D view) through SwiftShader: there is no GPU.
  const std::string cmd = "timeout 60 " + chromium().string() + " --headless --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader --enable-logging=stderr " +
                          "--user-data-dir=" + (dir.path() / "profile").string() + " --dump-dom file://" + page.string() + " 2>" +
                          err.string();
  FILE* p = popen(cmd.c_str(), "r");
  std::string dom;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) dom += buf.data();
  EXPECT_EQ(pclose(p), 0) << cmd;
  BrowserCheck out;
  std::smatch m;
  if (std::regex_search(dom, m, std::regex("<body[^>]*>"))) out.body = m.str();
  std::istringstream lines(readText(err));
  for (std::string l; std::getline(lines, l);)
    if (l.find(":CONSOLE") != std::string::npos) out.console += l + "\n";
  return out;
}

void checkSelfContained(const std::string& html, const std::vector<std::string>& sections) {
  for (const auto& s : sections) EXPECT_NE(html.find("<section id=\"" + s + "\">"), std::string::npos) << s;
  // Nothing is fetched: no attribute names a web address (the viewer's script holds XML name
  // spaces, which are not fetched; browse.mjs checks that the page makes no request).
  EXPECT_FALSE(std::regex_search(html, std::regex("(src|href)=\"(https?:)?//")));
  const std::regex src("src=\"([^\"]{0,5})");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), src); it != std::sregex_iterator(); ++it)
    EXPECT_EQ((*it)[1].str(), "data:") << "a picture that is not embedded";
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(Pictures, PlanPicturesShowThePartInItsSetupColours) {
  TempDir dir;
  const json r = runToReport(sourceDir() / "configs/examples/ctc01-straight.yaml", dir.path());
  ASSERT_EQ(r.at("pictures").at("plan"), "plan.png");
  ASSERT_EQ(r.at("pictures").at("plan_below"), "plan_below.png");
  std::vector<Picture> views;
  for (const char* file : {"plan.png", "plan_below.png"}) {
    const Picture p = readPng(dir.path() / file);
    ASSERT_EQ(p.width, 800);
    ASSERT_EQ(p.height, 600);
    // The background is white at the corners; the part fills the picture to its 6 % margin in
    // at least one direction.
    EXPECT_TRUE(p.white(0, 0) && p.white(799, 0) && p.white(0, 599) && p.white(799, 599)) << file;
    int x0 = p.width, x1 = -1, y0 = p.height, y1 = -1;
    for (int y = 0; y < p.height; ++y)
      for (int x = 0; x < p.width; ++x)
        if (!p.white(x, y)) x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    EXPECT_TRUE(x1 - x0 > 0.9 * 800 / 1.06 || y1 - y0 > 0.9 * 600 / 1.06) << file << ": " << x0 << ".." << x1 << " x " << y0 << ".." << y1;
    views.push_back(p);
  }
  // The colour of every setup that measures a face feature shows in one of the views (shaded: a
  // multiple of it), and the red of the inaccessible lug bore.
  std::set<int> colours = {-1};
  for (const auto& f : r.at("features"))
    if (f.contains("face") && f["setup"].is_number()) colours.insert(f["setup"].get<int>() - 1);  // numbers count from 1
  ASSERT_GE(colours.size(), 3u);
  for (int s : colours) {
    const auto c = app::setupColour(s);
    std::size_t hits = 0;
    for (const auto& p : views)
      for (int y = 0; y < p.height; ++y)
        for (int x = 0; x < p.width; ++x) {
          const auto q = p.at(x, y);
          const double k = static_cast<double>(q[0] + q[1] + q[2]) / (c[0] + c[1] + c[2]);
          if (k > 0.3 && std::abs(q[0] - k * c[0]) < 4 && std::abs(q[1] - k * c[1]) < 4 && std::abs(q[2] - k * c[2]) < 4) ++hits;
        }
    EXPECT_GT(hits, s < 0 ? 50u : 2000u) << "setup " << s + 1;
  }
}

TEST(Pictures, ConeMapCoversTheConesShareOfTheSphere) {
  TempDir dir;
  const json r = runToReport(sourceDir() / "configs/examples/ctc01-straight.yaml", dir.path());
  int checked = 0;
  for (const auto& f : r.at("features")) {
    const Picture map = readPng(dir.path() / f.at("map_image").get<std::string>());
    ASSERT_EQ(map.width, 720);
    ASSERT_EQ(map.height, 360);
    // Green pixels weighted by cos(latitude) are the cone's share of the sphere (graticule
    // lines and the marks excepted).
    double green = 0, all = 0;
    for (int y = 0; y < map.height; ++y) {
      const double w = std::cos((0.5 - (y + 0.5) / map.height) * M_PI);
      for (int x = 0; x < map.width; ++x) {
        const auto q = map.at(x, y);
        if (q == std::array<int, 3>{140, 210, 140}) green += w;
        if (q == std::array<int, 3>{140, 210, 140} || q == std::array<int, 3>{60, 60, 70}) all += w;
      }
    }
    EXPECT_NEAR(green / all, f.at("solid_angle_sr").get<double>() / (4 * M_PI), 0.02) << f["name"];
    const Picture sphere = readPng(dir.path() / f.at("sphere_image").get<std::string>());
    ASSERT_EQ(sphere.width, 320);
    EXPECT_TRUE(sphere.white(0, 0) && sphere.white(319, 319));
    EXPECT_FALSE(sphere.white(160, 160));
    ++checked;
  }
  EXPECT_EQ(checked, 5);
}

TEST(HtmlReport, InspectionPageIsCompleteAndLoadsInABrowser) {
  TempDir dir;
  runToReport(sourceDir() / "configs/examples/ctc01-straight.yaml", dir.path());
  const std::string html = readText(dir.path() / "report.html");
  checkSelfContained(html, {"summary", "view", "features", "setups", "pips", "pictures"});
  for (const char* name : {"p1", "top", "bottom", "side", "lug-hole"}) EXPECT_NE(html.find(std::string("<td>") + name + "</td>"), std::string::npos);
  // Each setup's alignment: CTC-01's straight-probe setups measure no plane along x and y.
  EXPECT_EQ(count(html, "<td>operator: no plane feature measured in this setup"), 3u);
  const std::size_t images = count(html, "<img ");
  EXPECT_EQ(images, 17u);  // the part from above and below, and three of each of the five cones
  if (chromium().empty()) GTEST_SKIP() << "no Chromium here (tools/bootstrap installs Debian's chromium)";
  const auto b = openInChromium(dir.path() / "report.html", dir);
  EXPECT_NE(b.body.find("data-sections-missing=\"0\""), std::string::npos) << b.body;
  EXPECT_NE(b.body.find("data-images=\"17/17\""), std::string::npos) << b.body;
#ifdef VANTAGE_HAS_VIEWER
  EXPECT_NE(b.body.find("data-viewer=\"ready\""), std::string::npos) << b.body;
#endif
  EXPECT_EQ(b.console, "");
}

TEST(HtmlReport, CalibrationPageIsCompleteAndLoadsInABrowser) {
  TempDir dir;
  runToReport(sourceDir() / "configs/examples/paper-tracker.yaml", dir.path());
  const std::string html = readText(dir.path() / "report.html");
  checkSelfContained(html, {"summary", "view", "stations", "coverage", "pictures"});
  const std::size_t images = count(html, "<img ");
  EXPECT_GE(images, 2u);
  if (chromium().empty()) GTEST_SKIP() << "no Chromium here (tools/bootstrap installs Debian's chromium)";
  const auto b = openInChromium(dir.path() / "report.html", dir);
  EXPECT_NE(b.body.find("data-sections-missing=\"0\""), std::string::npos) << b.body;
  EXPECT_NE(b.body.find("data-images=\"" + std::to_string(images) + "/" + std::to_string(images) + "\""), std::string::npos) << b.body;
  EXPECT_EQ(b.console, "");
}

TEST(HtmlReport, TheBrowserCheckSeesABrokenPage) {
  // The check can fail: a page with a script error and an undecodable picture.
  if (chromium().empty()) GTEST_SKIP() << "no Chromium here";
  TempDir dir;
  const auto page = dir.write("bad.html", "<html><body><img src=\"data:image/png;base64,AAAA\"><script>undefinedFn();</script>"
                                          "<script>window.addEventListener('load', function () { var i = document.images[0];"
                                          "document.body.setAttribute('data-images', '1/' + (i.naturalWidth > 0 ? 1 : 0)); });"
                                          "</script></body></html>");
  const auto b = openInChromium(page, dir);
  EXPECT_NE(b.body.find("data-images=\"1/0\""), std::string::npos) << b.body;
  EXPECT_NE(b.console.find("undefinedFn"), std::string::npos) << b.console;
}

// ---------------------------------------------------------------------------------------------
// The 3-D view, in a real browser (tools/viewer/test/browse.mjs: playwright-core driving Debian's
// chromium), checked against report.json.

/// What browse.mjs saw of a page (its browse.json); `extra` its options.
json browse(const std::filesystem::path& page, const TempDir& dir, const std::string& extra) {
  const auto script = sourceDir() / "tools/viewer/test/browse.mjs";
  const std::string cmd = "timeout 240 node '" + script.string() + "' '" + page.string() + "' '" + dir.path().string() + "' " + extra +
                          " > '" + (dir.path() / "browse.log").string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  EXPECT_EQ(rc, 0) << cmd << "\n" << readText(dir.path() / "browse.log");
  if (!std::filesystem::exists(dir.path() / "browse.json")) return json::object();
  return json::parse(readText(dir.path() / "browse.json"));
}

/// The checks every page passes: drawn, nothing logged, nothing fetched.
void expectACleanPage(const json& b) {
  EXPECT_FALSE(b.contains("failure")) << b.dump(1);
  EXPECT_EQ(b.at("dataset").value("viewer", ""), "ready") << b.dump(1);
  EXPECT_TRUE(b.at("errors").empty()) << b.at("errors").dump(1);
  EXPECT_TRUE(b.at("console").empty()) << b.at("console").dump(1);
  EXPECT_TRUE(b.at("requests").empty()) << b.at("requests").dump(1);
}

/// The counts the page says it drew, read back; and that `objects` is their sum.
json drawnCounts(const json& dataset) {
  const json counts = json::parse(dataset.value("counts", std::string("{}")));
  long sum = 0;
  for (const auto& [k, v] : counts.items()) sum += v.get<long>();
  EXPECT_EQ(std::to_string(sum), dataset.value("objects", "")) << counts.dump();
  return counts;
}

/// Pixels of a picture that are a shade of `c` (a multiple of it, as lighting makes them).
std::size_t shadesOf(const Picture& p, const std::array<std::uint8_t, 3>& c) {
  std::size_t hits = 0;
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x) {
      const auto q = p.at(x, y);
      if (std::max({q[0], q[1], q[2]}) - std::min({q[0], q[1], q[2]}) < 30) continue;  // greys
      const double k = static_cast<double>(q[0] * c[0] + q[1] * c[1] + q[2] * c[2]) / (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
      if (k > 0.2 && k < 1.3 && std::abs(q[0] - k * c[0]) < 12 && std::abs(q[1] - k * c[1]) < 12 && std::abs(q[2] - k * c[2]) < 12) ++hits;
    }
  return hits;
}

std::size_t differentPixels(const Picture& a, const Picture& b) {
  if (a.width != b.width || a.height != b.height) return static_cast<std::size_t>(a.width) * static_cast<std::size_t>(a.height);
  std::size_t n = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) n += a.at(x, y) != b.at(x, y);
  return n;
}

bool browserHere() {
#ifndef VANTAGE_HAS_VIEWER
  return false;
#else
  return !chromium().empty();
#endif
}

TEST(Viewer, DrawsThePlanAndOpensAFeaturesConeOnClick) {
  if (!browserHere()) GTEST_SKIP() << "no 3-D view in this build, or no Chromium (tools/bootstrap installs both)";
  TempDir dir;
  const json r = runToReport(sourceDir() / "configs/examples/ctc01-straight.yaml", dir.path());
  const json b = browse(dir.path() / "report.html", dir, "--below --click top --pip 2");
  expectACleanPage(b);
  const json counts = drawnCounts(b.at("dataset"));
  // What was drawn, against report.json.
  std::size_t points = 0, normals = 0;
  for (const auto& p : r.at("pips")) {
    points += p.at("points").size();
    for (const auto& m : p.value("probing", json::array())) normals += !m.at("normal").is_null();
  }
  EXPECT_EQ(counts.at("bodies"), r.at("scene").at("bodies").size());
  EXPECT_EQ(counts.at("features"), r.at("features").size());
  EXPECT_EQ(counts.at("setups"), r.at("setups").size());
  EXPECT_EQ(counts.at("points"), points);
  EXPECT_EQ(counts.at("normals"), normals);
  EXPECT_GT(points, 0u);
  EXPECT_EQ(counts.at("axes"), 1);
  EXPECT_EQ(counts.at("scale_bar"), 1);
  // The canvas is drawn: mostly white around the part, each face feature's setup colour in the
  // view from above one corner or in that from below the other.
  const Picture view = readPng(dir.path() / "view.png");
  ASSERT_GT(view.width, 600);
  std::size_t white = 0;
  for (int y = 0; y < view.height; ++y)
    for (int x = 0; x < view.width; ++x) white += view.white(x, y);
  const double covered = 1.0 - static_cast<double>(white) / (static_cast<double>(view.width) * view.height);
  EXPECT_GT(covered, 0.05);
  EXPECT_LT(covered, 0.95);
  std::set<int> colours;
  for (const auto& f : r.at("features"))
    if (f.contains("face") && f["setup"].is_number()) colours.insert(f["setup"].get<int>() - 1);
  ASSERT_FALSE(colours.empty());
  const Picture below = readPng(dir.path() / "view-below.png");
  EXPECT_GT(differentPixels(view, below), 1000u);
  for (int s : colours)
    EXPECT_GT(shadesOf(view, app::setupColour(s)) + shadesOf(below, app::setupColour(s)), 100u) << "setup " << s + 1;
  // PIP 2 chosen: its probe at each of its points.
  ASSERT_TRUE(b.contains("pip"));
  EXPECT_EQ(b.at("pip").value("pip", ""), "2");
  const std::size_t at = r.at("pips").at(1).at("points").size();
  const std::size_t parts = std::stoul(b.at("pip").value("probeParts", "0"));
  EXPECT_GE(parts, at);
  EXPECT_EQ(parts % at, 0u);
  EXPECT_GT(differentPixels(view, readPng(dir.path() / "view-pip.png")), 20u);
  // A click where the top face is seen opens its cone: the cube map of report.json, its solid
  // angle, and setup's direction free in it.
  ASSERT_TRUE(b.contains("click"));
  ASSERT_FALSE(b.at("click").at("at").is_null()) << "the viewer does not see the top face";
  const json& clicked = b.at("click").at("dataset");
  EXPECT_EQ(clicked.value("cone", ""), "top");
  const json* top = nullptr;
  for (const auto& f : r.at("features"))
    if (f.at("name") == "top") top = &f;
  ASSERT_NE(top, nullptr);
  ASSERT_EQ(top->at("gac").at("representation"), "cubemap");
  const CubeBitmap bits = CubeBitmap::fromBase64(top->at("gac").at("resolution").get<int>(), top->at("gac").at("bits").get<std::string>());
  EXPECT_EQ(clicked.value("conePixels", ""), std::to_string(bits.count()));
  EXPECT_NEAR(std::stod(clicked.value("coneSr", "0")), top->at("solid_angle_sr").get<double>(), 1e-5);
  EXPECT_EQ(clicked.value("coneSetupFree", ""), "true");
  EXPECT_GT(differentPixels(readPng(dir.path() / "view-pip.png"), readPng(dir.path() / "view-click.png")), 500u);
}

TEST(Viewer, DrawsTheSequenceAndPlaysIt) {
  if (!browserHere()) GTEST_SKIP() << "no 3-D view in this build, or no Chromium (tools/bootstrap installs both)";
  TempDir dir;
  const json r = runToReport(sourceDir() / "configs/examples/ctc01-program.yaml", dir.path());
  const json b = browse(dir.path() / "report.html", dir, "--play");
  expectACleanPage(b);
  const json counts = drawnCounts(b.at("dataset"));
  std::size_t moves = 0, paths = 0, retracts = 0;
  for (const auto& s : r.at("sequence").at("setups"))
    for (const auto& m : s.at("moves")) moves += m.at("waypoints").size() >= 2;
  for (const auto& p : r.at("pips"))
    if (p.contains("approach") && p["approach"].is_object())
      for (const auto& point : p["approach"].value("points", json::array())) {
        paths += point.value("path", json::array()).size() >= 2;
        retracts += point.value("retract", json::array()).size() >= 2;
      }
  EXPECT_GT(moves, 3u);
  EXPECT_EQ(counts.at("moves"), moves);
  EXPECT_EQ(counts.at("approach_paths"), paths);
  EXPECT_EQ(counts.at("retract_paths"), retracts);
  ASSERT_TRUE(b.contains("play"));
  EXPECT_GE(std::stoi(b.at("play").value("move", "0")), 3);
  EXPECT_EQ(b.at("play").value("playing", ""), "true");
}

TEST(Viewer, DrawsEveryPointsApproachAndRetractPath) {
  if (!browserHere()) GTEST_SKIP() << "no 3-D view in this build, or no Chromium (tools/bootstrap installs both)";
  TempDir dir;
  const json r = runToReport(sourceDir() / "configs/examples/tslot-approach.yaml", dir.path());
  const json b = browse(dir.path() / "report.html", dir, "");
  expectACleanPage(b);
  const json counts = drawnCounts(b.at("dataset"));
  std::size_t paths = 0, retracts = 0;
  for (const auto& p : r.at("pips"))
    for (const auto& point : p.at("approach").at("points")) {
      paths += point.at("path").size() >= 2;
      retracts += point.at("retract").size() >= 2;
    }
  EXPECT_GT(paths, 0u);
  EXPECT_EQ(counts.at("approach_paths"), paths);
  EXPECT_EQ(counts.at("retract_paths"), retracts);
}

TEST(Viewer, DrawsTheTrackerNetworkAndNamesAClickedTarget) {
  if (!browserHere()) GTEST_SKIP() << "no 3-D view in this build, or no Chromium (tools/bootstrap installs both)";
  TempDir dir;
  // The AS1 cell: stations on tripods on the floor, reference points, a network.
  const json r = runToReport(sourceDir() / "configs/examples/as1-cell-tracker.yaml", dir.path());
  const std::string target = r.at("targets").at(0).at("name").get<std::string>();
  const json b = browse(dir.path() / "report.html", dir, "--click '" + target + "'");
  expectACleanPage(b);
  const json counts = drawnCounts(b.at("dataset"));
  std::size_t sights = 0;
  for (const auto& s : r.at("stations")) sights += s.at("targets").size();
  const json& reg = r.at("cover").at("registration");
  EXPECT_EQ(counts.at("stations"), r.at("stations").size());
  EXPECT_EQ(counts.at("targets"), r.at("targets").size());
  EXPECT_EQ(counts.at("unseen"), r.value("unseen", json::array()).size());
  EXPECT_EQ(counts.at("sight_lines"), sights);
  EXPECT_EQ(counts.at("references"), reg.value("references", json::array()).size());
  EXPECT_EQ(counts.at("links"), reg.value("links", json::array()).size());
  EXPECT_GT(reg.value("links", json::array()).size(), 0u);
  ASSERT_TRUE(r.at("observation_space").contains("floor"));
  EXPECT_EQ(counts.at("tripods"), r.at("stations").size());
  ASSERT_FALSE(b.at("click").at("at").is_null()) << "the viewer does not see " << target;
  EXPECT_EQ(b.at("click").at("dataset").value("selected", ""), target);
}

TEST(Viewer, TheBrowserCheckSeesABrokenView) {
  // The checks can fail: a page whose mesh data was cut short says so and logs the error.
  if (!browserHere()) GTEST_SKIP() << "no 3-D view in this build, or no Chromium";
  TempDir dir;
  runToReport(sourceDir() / "configs/examples/ctc01-straight.yaml", dir.path());
  std::string html = readText(dir.path() / "report.html");
  const auto at = html.find("\"positions\":\"");
  ASSERT_NE(at, std::string::npos);
  html.insert(at + 13, "AAAAAAAAAAAAAAAA");  // 12 bytes more: three floats, one vertex too many
  const auto page = dir.write("broken.html", html);
  const json b = browse(page, dir, "");
  EXPECT_EQ(b.at("dataset").value("viewer", ""), "failed");
  EXPECT_NE(b.at("dataset").value("viewerError", "").find("does not have the"), std::string::npos) << b.dump(1);
  EXPECT_FALSE(b.at("errors").empty());
}

}  // namespace
