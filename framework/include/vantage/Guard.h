#pragma once
// The boundary between the host and a plugin's code. A guarded plugin forwards every call to
// the plugin and checks what comes back: the number and shape of results, that they are
// finite and of the representation asked for, that a cover covers. A plugin that throws
// something other than a vantage::Error (a std::out_of_range, a library's exception), or
// returns garbage, becomes a PluginError that names the plugin and what was wrong; the job
// never goes on with a bad result. Errors of the vantage kinds (an interrupt, a PluginError
// the plugin raised itself, bad input) pass through unchanged.
#include <memory>

#include "vantage/Accessibility.h"
#include "vantage/Approach.h"
#include "vantage/Exporter.h"
#include "vantage/Probe.h"
#include "vantage/SetCover.h"
#include "vantage/Visibility.h"

namespace vantage {

std::shared_ptr<AccessibilityBackend> guarded(std::shared_ptr<AccessibilityBackend> backend);
std::shared_ptr<SetCoverSolver> guarded(std::shared_ptr<SetCoverSolver> solver);
std::shared_ptr<VisibilityBackend> guarded(std::shared_ptr<VisibilityBackend> backend);
std::shared_ptr<ApproachVerifier> guarded(std::shared_ptr<ApproachVerifier> verifier);
std::shared_ptr<PlanExporter> guarded(std::shared_ptr<PlanExporter> exporter);

/// Checks a batch of cones from `who` (e.g. "accessibility backend 'raster'"): `expected`
/// cones, none null, each of the representation `representation`, and the first and every
/// 64th with a solid angle in [0, 4 pi]. Throws PluginError naming `who` and the first bad cone.
void checkCones(const std::string& who, const std::vector<ConePtr>& cones, std::size_t expected,
                const std::string& representation);

/// Runs a probe's analyse() and checks its results: one per feature, each with a GAC and a
/// WGAC, as many point cones as points, every cone as checkCones() wants it. Foreign
/// exceptions and bad results become PluginErrors naming the probe.
std::vector<FeatureAccessibility> analyseChecked(ProbeModel& probe, const ProbeContext& context,
                                                 std::span<const Feature> features);

}  // namespace vantage
