#pragma once
// Measurement uncertainty of a laser-tracker plan (docs/calibration.md, "Uncertainty"): a
// tracker error model of the kind trackers are specified by (a maximum permissible error in the
// manner of ASME B89.4.19: a range error a + b·d along the beam, an angular error c that moves
// the point c·d across it), with a penalty for beams that meet the SMR off its axis; every
// target's expanded uncertainty (k = 2) from the station that measures it; and the network's
// uncertainty by Monte Carlo simulation of the measurements and of the registrations that tie the
// stations together.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "vantage/Termination.h"
#include "vantage/Types.h"
#include "vantage/Visibility.h"
#include "vantage/planning/Network.h"

namespace vantage::planning {

/// The tracker's errors as expanded values (k = 2, the way specifications state maximum
/// permissible errors), in the problem's length unit. The defaults are for millimetres: 10 µm +
/// 1 µm/m in range, 6 µrad in angle (6 µm per metre across the beam), typical of a current
/// tracker's specification.
struct TrackerErrorModel {
  double rangeConstant = 0.010;      ///< a, length
  double rangeProportional = 1e-6;   ///< b, per unit length measured (1 µm/m = 1e-6)
  double angular = 6e-6;             ///< c, rad
  /// The range error grows by the factor 1 + p (1 - cos θ), θ the angle between the beam and the
  /// target's normal (its SMR's axis); 0 where the target has no normal.
  double incidencePenalty = 1.0;
};

/// What the plan does with the uncertainty: report it always; with `minimize`, choose among the
/// fewest stations those whose worst target uncertainty (each target from its best station) is
/// smallest — the objective's second level.
struct UncertaintyOptions {
  TrackerErrorModel model;
  bool minimize = false;
  std::size_t samples = 2000;  ///< Monte Carlo samples of the network (0: none)
  std::uint64_t seed = 1;
};

/// Standard deviations (k = 1) of one measured point: along the beam and across it (each of the
/// two directions across).
struct BeamSigma {
  double along = 0.0, across = 0.0;
};
BeamSigma beamSigma(const TrackerErrorModel& model, const Vec3& station, const MeasurementTarget& point);

/// The expanded (k = 2) 3-D uncertainty of a point measured from a station:
/// 2 sqrt(along² + 2 across²).
double pointUncertainty(const TrackerErrorModel& model, const Vec3& station, const MeasurementTarget& point);

/// A station network as it is measured and registered: each station measures the reference
/// points it sees and the targets assigned to it; every station but the root is registered to its
/// parent (a breadth-first tree of links from the station with most links) by the best-fit rigid
/// transformation (Umeyama, no scale) of the points both measure, the transformations chained to
/// the root's frame, as a crew chains its registrations.
struct NetworkSimulation {
  TrackerErrorModel model;
  std::vector<Vec3> stations;
  std::vector<MeasurementTarget> targets;
  std::vector<int> stationOf;                          ///< per target: its station, or -1 (not measured)
  std::vector<MeasurementTarget> references;
  std::vector<std::vector<std::size_t>> seen;          ///< per station: the reference points it measures
  std::vector<int> parent;                             ///< per station: the one it is registered to, -1 the root
  std::vector<std::vector<std::size_t>> shared;        ///< per station: the points it registers to its parent by
  std::vector<std::size_t> order;                      ///< the stations, parents before children

  /// Standard normal numbers needed by one simulated measurement of the whole network.
  std::size_t noiseSize() const;
  /// The targets' measured positions in the root's frame, for the given standard normal noise
  /// (noiseSize() numbers; all zero: the true positions). Targets not measured: NaN.
  std::vector<Vec3> measure(const std::vector<double>& noise) const;
};

/// The simulation of a plan's stations (indices into `positions`), with its links (StationLink,
/// between indices into `stations`) and reference rows (per position, the reference points it sees).
NetworkSimulation networkSimulation(const TrackerErrorModel& model, const std::vector<Vec3>& positions,
                                    const std::vector<std::size_t>& stations, const std::vector<MeasurementTarget>& targets,
                                    const std::vector<int>& stationOf, const std::vector<MeasurementTarget>& references,
                                    const std::vector<boost::dynamic_bitset<>>& referenceRows,
                                    const std::vector<StationLink>& links);

/// Per target: the expanded (k = 2) 3-D uncertainty of its position in the network's frame,
/// 2 sqrt(mean squared error) over `samples` simulated measurements (a fixed seed: the same
/// numbers each run); NaN for a target not measured. Polls `stop` (InterruptedError).
std::vector<double> monteCarloUncertainty(const NetworkSimulation& network, std::size_t samples, std::uint64_t seed,
                                          const Termination& stop = Termination());

}  // namespace vantage::planning
