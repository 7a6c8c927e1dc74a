#pragma once
// The 3-D viewer of report.html (docs/report.md, "The 3-D view"): a script bundled from
// tools/viewer at build time (three.js), and the data it draws beyond report.json.
#include <nlohmann/json.hpp>

#include <string_view>
#include <vector>

#include "vantage/Config.h"
#include "vantage/Probe.h"
#include "vantage/Scene.h"

namespace vantage::app {

/// The viewer's script, or empty in a build configured with -DVANTAGE_VIEWER=OFF.
std::string_view viewerScript();

/// Every body's triangles for the viewer: vertices (float32) and triangles (uint32) as base64,
/// the triangles ordered by face id with one [face, first, count] run per face (in indices).
nlohmann::json viewerBodies(const Scene& scene);

/// A probe assembly in the scene's axes, relative to the ball's centre: each part of
/// ProbeModel::geometry turned from the probe's frame (tip direction along +Z), lengths cut to
/// `reach` (a half-line's 10^6 would hide the scene).
nlohmann::json viewerAssembly(const std::vector<ProbePrimitive>& parts, const Vec3& tipDirection, double reach);

/// Whether `output.viewer` (default true) asks for the 3-D view.
bool viewerWanted(const ConfigNode& root);

}  // namespace vantage::app
