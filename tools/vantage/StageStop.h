#pragma once
// The tests' deterministic stop (docs/robustness.md, "Test hooks"): VANTAGE_TEST_STOP_AT=STAGE[@ITEMS]
// stops a job where the progress of its first stage whose name begins with STAGE reports ITEMS
// items done (0, the default: where the stage begins). A job with limits.time_s has its time
// limit count as passed from then on; a job without one waits there until it is interrupted
// (Ctrl-C, SIGTERM), saying so on stderr. Either way the stage's next check of its termination
// condition stops the job, so that a test stops any stage in its middle without racing a clock: a
// stage that did not check would run on to its end.
#include <optional>
#include <string>

#include "vantage/Progress.h"
#include "vantage/Termination.h"

namespace vantage::app {

class StageStop final : public ProgressReporter {
 public:
  /// The stop VANTAGE_TEST_STOP_AT asks for, passing everything on to `inner`; none when the
  /// variable is unset or empty. `timeLimited`: whether the job has limits.time_s.
  static std::optional<StageStop> fromEnvironment(ProgressReporter& inner, bool timeLimited);

  /// True once a StageStop of a time-limited job has reached its point (false without one): a
  /// part of every job's termination condition (openJob).
  static Termination timeLimitPassed();

  void begin(const std::string& stage, std::size_t total) override;
  void advance(std::size_t done) override;
  void end() override { inner_->end(); }
  void message(const std::string& text) override { inner_->message(text); }

 private:
  StageStop(ProgressReporter& inner, std::string stage, std::size_t items, bool timeLimited);
  void stop(std::size_t done);

  ProgressReporter* inner_;
  std::string stage_;
  std::size_t items_;
  bool timeLimited_;
  bool inStage_ = false, stopped_ = false;
};

}  // namespace vantage::app
