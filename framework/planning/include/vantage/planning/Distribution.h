#pragma once
// Runs over several processes (docs/planning.md, "Distributed runs"): every process holds the same
// problem, read from the same config; process 0 (rank 0) plans, and the expensive steps' work —
// the features' cones, a bent probe's usable states per setup, the visibility matrix's rows — is
// dealt to every process in chunks, on demand, and gathered back on rank 0 in chunk order, so
// that the plan equals the one-process plan. The planning library knows the chunks and their
// encodings; a Cluster (the command-line tool's over MPI) moves them.
#include <cstddef>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "vantage/Approach.h"
#include "vantage/Cone.h"
#include "vantage/Error.h"
#include "vantage/Probe.h"
#include "vantage/Progress.h"
#include "vantage/Termination.h"
#include "vantage/Visibility.h"

namespace vantage::planning {

struct InspectionProblem;
struct CalibrationProblem;

/// A process of the run that failed or ended while it held work: the run stops there as an
/// interrupted one does (the plan keeps what was finished), and says which rank and what work.
class RankFailure : public InterruptedError {
 public:
  RankFailure(int rank, const std::string& what) : InterruptedError(what), rank_(rank) {}
  int rank() const noexcept { return rank_; }

 private:
  int rank_;
};

/// What a served process computes for a task's chunk: its encoded result from its encoded payload
/// and the deal's common part (what every chunk of it needs, sent to each process once).
using TaskHandler =
    std::function<std::string(const std::string& task, const std::string& common, const std::string& payload)>;

/// The processes of one run.
class Cluster {
 public:
  virtual ~Cluster();
  virtual int rank() const = 0;
  virtual int ranks() const = 0;
  /// Rank 0: the chunks `payloads` of `task`, each computed on whichever process is free next
  /// (this one through `local`), each result passed to `accept` in this thread, in chunk order.
  /// `common` (may be empty) goes to every other process once, before its first chunk, and to
  /// the handler with each chunk there.
  /// Shows `progress` as the stage `stage` of the weights' sum items, advanced by `weights[k]`
  /// as chunk k is accepted. Throws InterruptedError when `stop` fires, RankFailure when a
  /// process fails (its error) or ends while holding chunks (naming them through `describe`).
  virtual void deal(const std::string& task, const std::string& stage, const std::string& common,
                    const std::vector<std::string>& payloads,
                    const std::vector<std::size_t>& weights, const std::function<std::string(const std::string&)>& local,
                    const std::function<void(std::size_t, const std::string&)>& accept,
                    const std::function<std::string(std::size_t)>& describe, const Termination& stop,
                    ProgressReporter& progress) = 0;
  /// The other ranks: computes what rank 0 deals, until rank 0 ends the run.
  virtual void serve(const TaskHandler& handler) = 0;
  /// Seconds each rank spent computing chunks, and the chunks it computed (by rank), in all and
  /// by task.
  virtual std::vector<double> busySeconds() const = 0;
  virtual std::vector<std::size_t> chunksComputed() const = 0;
  virtual std::map<std::string, std::vector<std::size_t>> chunksByTask() const = 0;
};

/// True when the problem's work goes to more than one process.
bool distributed(const Cluster* cluster);

/// Feature results in the form chunks travel in (CBOR): cones as their representation serializes
/// them, points and tip samples as doubles, the probe's fields as they are.
std::string encodeAccessibility(const std::vector<FeatureAccessibility>& results);
/// The inverse, through the problem's cone representation; InputError on malformed data.
std::vector<FeatureAccessibility> decodeAccessibility(const std::string& bytes, const ConeRepresentation& cones);

/// The "cones" task's work: the features [first, last) a payload names (CBOR {first, last}),
/// analysed on `problem`'s plugins as they are (its backend seeing the whole scene), encoded.
std::string coneChunk(const InspectionProblem& problem, const Termination& stop, const std::string& payload);
/// The payload naming features [first, last).
std::string coneRange(std::size_t first, std::size_t last);

/// The "visibility" task's work: the rows of `base`'s targets from the positions a payload
/// holds (encodePositions), computed by `backend`, encoded.
std::string visibilityChunk(VisibilityBackend& backend, const VisibilityProblem& base, const Termination& stop,
                            const std::string& payload);

/// Visibility rows as chunks carry them (a bit string per row), the positions a chunk asks for.
std::string encodeVisibilityRows(const VisibilityMatrix& matrix);
VisibilityMatrix decodeVisibilityRows(const std::string& bytes);
std::string encodePositions(const std::vector<Vec3>& positions);
std::vector<Vec3> decodePositions(const std::string& bytes);

/// `total` items in consecutive chunks of about an eighth of a rank's share, at least `least` a
/// chunk: each chunk's count.
struct Chunks {
  std::size_t size = 0;   ///< items a chunk (the last may hold fewer)
  std::size_t total = 0;  ///< items in all
  std::vector<std::size_t> counts;
  std::size_t first(std::size_t chunk) const { return chunk * size; }
  /// "first to last of total (chunk k of m)", numbered from 1, for a chunk's description.
  std::string range(std::size_t chunk) const;
};
Chunks chunksOf(std::size_t total, std::size_t ranks, std::size_t least);
/// Points (a round's positions, a batch's setups) in such chunks, with each chunk's payload
/// (encodePositions).
struct PointChunks : Chunks {
  std::vector<std::string> payloads;
};
PointChunks pointChunks(std::span<const Vec3> points, std::size_t ranks, std::size_t least);

/// The "bent-states" task's work: for the setups a payload holds (encodePositions), which of the
/// probe's states (ProbeModel::states) are usable for each of the accessible features whose
/// results `accessible` holds (the deal's common part, encodeAccessibility), encoded.
std::string bentStatesChunk(const InspectionProblem& problem, const std::vector<FeatureAccessibility>& accessible,
                            const Termination& stop, const std::string& payload);
/// Per setup, per feature, the usable states (a bit per state), as chunks carry them; decoding
/// checks the counts of setups and features rank 0 asked for.
std::string encodeUsableStates(const std::vector<std::vector<boost::dynamic_bitset<>>>& usable);
std::vector<std::vector<boost::dynamic_bitset<>>> decodeUsableStates(const std::string& bytes, std::size_t setups,
                                                                     std::size_t features);

/// Approach and transit checks as chunks carry them: each item is the requests of one (feature,
/// state) pair, a point after another, or one transit's request. A served process answers an
/// item's requests in order, up to the first that is not verified (as ApproachCheck does), each
/// with the seconds it took. Requests travel without their scene: every rank holds the same.
struct ApproachAnswer {
  std::vector<ApproachResult> results;
  std::vector<double> seconds;
};
std::string encodeApproachItems(const std::vector<std::vector<ApproachRequest>>& items);
/// The inverse, the requests pointing at `scene`; InputError on malformed data.
std::vector<std::vector<ApproachRequest>> decodeApproachItems(const std::string& bytes, const Scene& scene);
std::string encodeApproachAnswers(const std::vector<ApproachAnswer>& answers);
/// The inverse; decoding checks the count of items rank 0 asked for.
std::vector<ApproachAnswer> decodeApproachAnswers(const std::string& bytes, std::size_t items);
/// The answers to `items`, each verified by `verifier` in order up to its first failure.
std::vector<ApproachAnswer> answerApproaches(ApproachVerifier& verifier, const std::vector<std::vector<ApproachRequest>>& items,
                                             const Termination& stop);
/// The "approach" task's work: the answers to the items a payload holds (encodeApproachItems),
/// on `scene`, encoded.
std::string approachChunk(ApproachVerifier& verifier, const Scene& scene, const Termination& stop, const std::string& payload);
/// The answers to `items` over the cluster's ranks (in chunks of about an eighth of a rank's
/// share, at least one item), in the order of the items; `what` names the items in a failing
/// rank's error ("approach checks", "planned transits").
std::vector<ApproachAnswer> dealtApproaches(Cluster& cluster, ApproachVerifier& verifier,
                                            const std::vector<std::vector<ApproachRequest>>& items, const std::string& what,
                                            const Termination& stop, ProgressReporter& progress);

/// The tasks of an inspection problem a served process computes ("cones": a range of features;
/// "bent-states": a bent probe's usable states for a list of setups; "approach": approach and
/// transit checks), on the problem's plugins behind their guards, stopping when `stop` fires.
TaskHandler inspectionTasks(const InspectionProblem& problem, const Termination& stop);
/// The same for a calibration problem ("visibility": the rows of a list of positions, the
/// given reference points as columns after the targets, as planCalibration asks for them).
TaskHandler calibrationTasks(const CalibrationProblem& problem, const Termination& stop);

}  // namespace vantage::planning
