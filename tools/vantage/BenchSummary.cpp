// bench.html and the bench's SVG plots: speed against problem size (log-log, one series per
// plugin and kind) and mismatch against the reference, from bench.json's rows (each with kind,
// label, size, speed, mismatch_vs_reference; docs/cli.md, bench).
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>

#include "Job.h"
#include "vantage/Files.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace vantage::app {
namespace {

std::string esc(const std::string& s) { return htmlEscape(s); }

std::string num(double v, int precision = 3) {
  std::ostringstream os;
  os << std::setprecision(precision) << v;
  return os.str();
}

std::string colour(std::size_t k) {
  const std::array<std::uint8_t, 3> c = setupColour(static_cast<int>(k));
  std::ostringstream os;
  os << "rgb(" << int(c[0]) << "," << int(c[1]) << "," << int(c[2]) << ")";
  return os.str();
}

struct Point {
  double x, y;
};

/// A log-log scatter, one series (joined in order of x) per name.
std::string scatter(const std::string& title, const std::string& xLabel, const std::string& yLabel,
                    const std::map<std::string, std::vector<Point>>& series) {
  const double w = 640, h = 400, left = 70, right = 170, top = 30, bottom = 50;
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& [name, pts] : series)
    for (const auto& p : pts) {
      x0 = std::min(x0, std::log10(p.x)), x1 = std::max(x1, std::log10(p.x));
      y0 = std::min(y0, std::log10(p.y)), y1 = std::max(y1, std::log10(p.y));
    }
  x0 = std::floor(x0), x1 = std::max(std::ceil(x1), x0 + 1);
  y0 = std::floor(y0), y1 = std::max(std::ceil(y1), y0 + 1);
  auto px = [&](double x) { return left + (std::log10(x) - x0) / (x1 - x0) * (w - left - right); };
  auto py = [&](double y) { return h - bottom - (std::log10(y) - y0) / (y1 - y0) * (h - top - bottom); };
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w << "\" height=\"" << h << "\" viewBox=\"0 0 " << w << " " << h
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << w / 2 << "\" y=\"18\" text-anchor=\"middle\" font-size=\"14\">" << esc(title) << "</text>\n";
  for (double e = x0; e <= x1 + 1e-9; ++e) {
    const double x = left + (e - x0) / (x1 - x0) * (w - left - right);
    s << "<line x1=\"" << x << "\" y1=\"" << top << "\" x2=\"" << x << "\" y2=\"" << h - bottom << "\" stroke=\"#ddd\"/>"
      << "<text x=\"" << x << "\" y=\"" << h - bottom + 16 << "\" text-anchor=\"middle\">1e" << e << "</text>\n";
  }
  for (double e = y0; e <= y1 + 1e-9; ++e) {
    const double y = h - bottom - (e - y0) / (y1 - y0) * (h - top - bottom);
    s << "<line x1=\"" << left << "\" y1=\"" << y << "\" x2=\"" << w - right << "\" y2=\"" << y << "\" stroke=\"#ddd\"/>"
      << "<text x=\"" << left - 6 << "\" y=\"" << y + 4 << "\" text-anchor=\"end\">1e" << e << "</text>\n";
  }
  s << "<text x=\"" << (left + w - right) / 2 << "\" y=\"" << h - 12 << "\" text-anchor=\"middle\">" << esc(xLabel) << "</text>\n"
    << "<text transform=\"translate(16," << (top + h - bottom) / 2 << ") rotate(-90)\" text-anchor=\"middle\">" << esc(yLabel)
    << "</text>\n";
  std::size_t k = 0;
  for (const auto& [name, given] : series) {
    std::vector<Point> pts = given;
    std::sort(pts.begin(), pts.end(), [](const Point& a, const Point& b) { return a.x < b.x; });
    const std::string c = colour(k);
    if (pts.size() > 1) {
      s << "<polyline fill=\"none\" stroke=\"" << c << "\" points=\"";
      for (const auto& p : pts) s << px(p.x) << "," << py(p.y) << " ";
      s << "\"/>\n";
    }
    for (const auto& p : pts)
      s << "<circle class=\"point\" cx=\"" << px(p.x) << "\" cy=\"" << py(p.y) << "\" r=\"4\" fill=\"" << c << "\"><title>" << esc(name)
        << ": " << num(p.x) << ", " << num(p.y) << "</title></circle>\n";
    const double ly = top + 16 * static_cast<double>(k) + 8;
    s << "<circle cx=\"" << w - right + 14 << "\" cy=\"" << ly << "\" r=\"4\" fill=\"" << c << "\"/><text x=\"" << w - right + 24
      << "\" y=\"" << ly + 4 << "\">" << esc(name) << "</text>\n";
    ++k;
  }
  s << "</svg>\n";
  return s.str();
}

/// Horizontal bars, one per row, of a fraction in [0, 1].
std::string bars(const std::string& title, const std::vector<std::pair<std::string, double>>& rows) {
  const double w = 640, left = 260, right = 80, top = 30, bar = 18;
  const double h = top + bar * static_cast<double>(rows.size()) + 30;
  double most = 0;
  for (const auto& [name, v] : rows) most = std::max(most, v);
  if (most <= 0) most = 1;
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w << "\" height=\"" << h << "\" viewBox=\"0 0 " << w << " " << h
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << w / 2 << "\" y=\"18\" text-anchor=\"middle\" font-size=\"14\">" << esc(title) << "</text>\n";
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const double y = top + bar * static_cast<double>(k);
    const double len = rows[k].second / most * (w - left - right);
    s << "<text x=\"" << left - 6 << "\" y=\"" << y + 13 << "\" text-anchor=\"end\">" << esc(rows[k].first) << "</text>"
      << "<rect class=\"bar\" x=\"" << left << "\" y=\"" << y + 2 << "\" width=\"" << len << "\" height=\"" << bar - 4
      << "\" fill=\"" << colour(k) << "\"><title>" << esc(rows[k].first) << ": " << num(rows[k].second, 4) << "</title></rect>"
      << "<text x=\"" << left + len + 4 << "\" y=\"" << y + 13 << "\">" << num(rows[k].second, 3) << "</text>\n";
  }
  s << "</svg>\n";
  return s.str();
}

std::string cell(const json& v) {
  if (v.is_null()) return "–";
  if (v.is_number_float()) return num(v.get<double>(), 4);
  if (v.is_string()) return esc(v.get<std::string>());
  if (v.is_array() && v.size() > 8) return std::to_string(v.size()) + " values";
  return esc(v.dump());
}

}  // namespace

void writeBenchSummary(OutputFolder& folder, const json& bench) {
  const json& results = bench.at("results");
  // The columns of each kind's table: those its rows have, in their first row's order.
  std::map<std::string, std::vector<const json*>> byKind;
  for (const auto& r : results) byKind[r.value("kind", std::string("accessibility"))].push_back(&r);
  std::ostringstream page;
  page << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Vantage bench</title>\n"
       << "<style>body{font:14px/1.4 sans-serif;margin:2em;color:#222}table{border-collapse:collapse;margin:.5em 0}"
          "td,th{border:1px solid #ccc;padding:2px 6px;text-align:left}th{background:#f0f0f0}svg{margin:4px;border:1px solid #ddd}"
          "</style></head><body>\n<h1>Vantage bench</h1>\n<p>"
       << esc(bench.value("config_file", std::string())) << " · vantage " << esc(bench.value("vantage_version", std::string()))
       << " · " << results.size() << " rows</p>\n";
  std::vector<std::pair<std::string, double>> mismatch;
  std::size_t plots = 0;
  for (const auto& entry : byKind) {
    const std::string& kind = entry.first;
    const std::vector<const json*>& rows = entry.second;  // named, not bound: lambdas below use it
    page << "<section id=\"" << esc(kind) << "\"><h2>" << esc(kind) << "</h2>\n";
    std::map<std::string, std::vector<Point>> series;
    std::string sizeUnit, speedUnit;
    for (const json* r : rows) {
      const json size = r->value("size", json()), speed = r->value("speed", json());
      if (size.is_number() && speed.is_number() && size.get<double>() > 0 && speed.get<double>() > 0) {
        series[r->value("label", r->value("plugin", std::string("?")))].push_back({size.get<double>(), speed.get<double>()});
        sizeUnit = r->value("size_unit", std::string());
        speedUnit = r->value("speed_unit", std::string());
      }
      const json m = r->value("mismatch_vs_reference", json());
      if (m.is_number())
        mismatch.push_back({(r->contains("config") ? r->at("config").get<std::string>() + ": " : std::string()) + kind + " " +
                                r->value("label", std::string()) +
                                (r->contains("resolution") ? " N=" + std::to_string(r->at("resolution").get<int>()) : std::string()),
                            m.get<double>()});
    }
    if (!series.empty()) {
      const std::string file = "speed-" + kind + ".svg";
      const std::string svg = scatter(kind + ": speed against problem size", sizeUnit, speedUnit, series);
      writeFileAtomically(folder.file(file), svg);
      page << svg;  // drawn in the page too: it stays one self-contained file
      ++plots;
    }
    // The names first, then the common figures, then what each kind adds, alphabetically.
    std::vector<std::string> columns = {"config", "plugin", "label", "size", "size_unit", "median_s", "speed", "speed_unit",
                                        "mismatch_vs_reference"};
    columns.erase(std::remove_if(columns.begin(), columns.end(),
                                 [&](const std::string& c) { return std::none_of(rows.begin(), rows.end(), [&](const json* r) { return r->contains(c); }); }),
                  columns.end());
    for (const json* r : rows)
      for (const auto& [k, v] : r->items())
        if (std::find(columns.begin(), columns.end(), k) == columns.end() && k != "kind" && k != "seconds") columns.push_back(k);
    page << "<table><thead><tr>";
    for (const auto& c : columns) page << "<th>" << esc(c) << "</th>";
    page << "</tr></thead><tbody>\n";
    for (const json* r : rows) {
      page << "<tr>";
      for (const auto& c : columns) page << "<td>" << cell(r->value(c, json())) << "</td>";
      page << "</tr>\n";
    }
    page << "</tbody></table></section>\n";
  }
  if (!mismatch.empty()) {
    const std::string svg = bars("mismatch against the reference (fraction of pairs or pixels)", mismatch);
    writeFileAtomically(folder.file("mismatch.svg"), svg);
    page << "<section id=\"mismatch\"><h2>mismatch</h2>" << svg << "</section>\n";
    ++plots;
  }
  page << "<script>document.body.dataset.plots = '" << plots << "';</script>\n</body></html>\n";
  writeFileAtomically(folder.file("bench.html"), page.str());
}

}  // namespace vantage::app
