#include "StageStop.h"

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <thread>

#include "vantage/Error.h"

namespace vantage::app {

namespace {
std::atomic<bool> limitPassed{false};
}  // namespace

std::optional<StageStop> StageStop::fromEnvironment(ProgressReporter& inner, bool timeLimited) {
  limitPassed = false;
  const char* env = std::getenv("VANTAGE_TEST_STOP_AT");
  if (!env || !*env) return std::nullopt;
  std::string stage = env;
  std::size_t items = 0;
  if (const auto at = stage.rfind('@'); at != std::string::npos) {
    const std::string count = stage.substr(at + 1);
    char* end = nullptr;
    const unsigned long long n = std::strtoull(count.c_str(), &end, 10);
    if (count.empty() || *end != '\0' || count[0] == '-')
      throw Error(ErrorKind::Usage, "VANTAGE_TEST_STOP_AT='" + std::string(env) + "': expected STAGE or STAGE@ITEMS (a whole number)");
    items = static_cast<std::size_t>(n);
    stage.resize(at);
  }
  return StageStop(inner, stage, items, timeLimited);
}

Termination StageStop::timeLimitPassed() {
  return Termination([] { return limitPassed.load(); });
}

StageStop::StageStop(ProgressReporter& inner, std::string stage, std::size_t items, bool timeLimited)
    : inner_(&inner), stage_(std::move(stage)), items_(items), timeLimited_(timeLimited) {}

void StageStop::begin(const std::string& stage, std::size_t total) {
  inner_->begin(stage, total);
  inStage_ = !stopped_ && stage.starts_with(stage_);
  if (inStage_ && items_ == 0) stop(0);
}

void StageStop::advance(std::size_t done) {
  inner_->advance(done);
  if (inStage_ && !stopped_ && done >= items_) stop(done);
}

void StageStop::stop(std::size_t done) {
  stopped_ = true;
  std::cerr << "vantage: stopping at '" << stage_ << "' (" << done << " items done): "
            << (timeLimited_ ? "the time limit counts as passed" : "waiting to be interrupted") << " (VANTAGE_TEST_STOP_AT)"
            << std::endl;
  if (timeLimited_) {
    limitPassed = true;
    return;
  }
  while (!Termination::interrupted()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

}  // namespace vantage::app
