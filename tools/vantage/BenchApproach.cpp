// `vantage bench CONFIG` with `bench: {planners: [...]}`: the approach-planner benchmark. The
// inspection job runs as configured (its `approach` verifier, direct move first); every
// verification it makes is then repeated by each listed planner with the direct move off, so the
// planners are timed on the very problems the plan poses. Writes approach-bench.log in OMPL's
// benchmark-log format (ompl_benchmark_statistics.py and Planner Arena read it), and
// approach-bench.json with the figures per point, per PIP and for the whole plan.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <numeric>
#include <sstream>

#include "Job.h"
#include "vantage/Files.h"
#include "vantage/Approach.h"
#include "vantage/Error.h"

namespace fs = std::filesystem;

namespace vantage::app {
namespace {

using Clock = std::chrono::steady_clock;

// The statuses in the order of the log's enum.
constexpr ApproachStatus kStatuses[] = {ApproachStatus::Verified, ApproachStatus::InvalidGoal, ApproachStatus::InvalidStart,
                                        ApproachStatus::NoPath, ApproachStatus::Timeout};

int statusIndex(ApproachStatus s) {
  for (int i = 0; i < 5; ++i)
    if (kStatuses[i] == s) return i;
  return 0;
}

struct Run {
  std::size_t pip = 0;    ///< index of the (feature, state) verification
  std::size_t point = 0;  ///< within the feature
  double seconds = 0;
  ApproachStatus status = ApproachStatus::NoPath;
  double length = 0;
  std::size_t segments = 0;
  bool direct = false;
};

struct Planner {
  std::string name;  ///< as written in the log
  std::string planner;
  std::shared_ptr<ApproachVerifier> verifier;  ///< null for the job's own verifier
  std::vector<Run> runs;
};

Run makeRun(std::size_t pip, const ApproachEvent& e, const ApproachResult& r, double seconds) {
  Run run;
  run.pip = pip;
  run.point = e.point;
  run.seconds = seconds;
  run.status = r.status;
  run.length = r.length;
  run.segments = r.path.empty() ? 0 : r.path.size() - 1;
  run.direct = r.planner == "direct";
  return run;
}

std::string isoNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::ostringstream os;
  os << std::put_time(&tm, "%Y-%m-%dT%H:%M:%S");
  return os.str();
}

std::string hostName() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "UNKNOWN";
  return buf;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace

RunResult runApproachBench(const ConfigNode& root, PluginHost& host, ProgressReporter& progress, const RunOptions& options) {
  root.require("task").asChoice({"inspection"});
  ConfigNode bench = root.require("bench");
  bench.allowOnly({"planners", "runs", "time_limit_s"});
  if (!root["approach"].defined())
    bench.fail("the planner benchmark repeats the job's approach verifications: add an approach section, e.g. "
               "approach: {plugin: ompl-approach}");
  const PluginChoice choice = parsePluginChoice(root["approach"], "approach", host);
  ConfigNode list = bench.require("planners");
  list.expectSequence();
  if (list.size() == 0) list.fail("list at least one planner, e.g. [RRTConnect, RRTstar, BITstar]");
  const int runs = bench["runs"].defined() ? static_cast<int>(bench["runs"].asInt(1, 1000)) : 1;
  const double timeLimit = bench["time_limit_s"].defined() ? bench["time_limit_s"].asDouble(0.001, 3600.0)
                           : choice.params.has("time_limit_s") ? choice.params.getDouble("time_limit_s")
                                                                : 1.0;
  if (!choice.params.has("planner") || !choice.params.has("direct"))
    root["approach"].fail("approach plugin '" + choice.name + "' has no 'planner' and 'direct' parameters to benchmark");

  std::vector<Planner> planners;
  planners.push_back({"vantage_" + choice.name + "_direct_then_" + choice.params.getString("planner"),
                      choice.params.getString("planner"), nullptr, {}});
  for (std::size_t i = 0; i < list.size(); ++i) {
    PluginChoice c = choice;
    const std::string name = list.at(i).asString();
    c.params.set("planner", name);
    c.params.set("direct", false);
    c.params.set("time_limit_s", timeLimit);
    try {
      planners.push_back({"geometric_" + name, name, host.create<ApproachVerifier>("approach", c.name, c.params), {}});
    } catch (const Error& e) {
      if (e.kind() == ErrorKind::Interrupted) throw;
      list.at(i).fail(e.what());
    }
  }
  bool images = false;
  const fs::path outDir = outputDir(root, options, images);
  if (options.validateOnly) return runInspection(root, host, progress, options);
  OutputFolder folder(outDir);  // checked and locked before the work

  // The job, with every verification repeated by each planner.
  std::map<std::pair<std::string, std::string>, std::size_t> pipIds;
  std::vector<std::string> pipNames;
  std::string lastKey;
  const auto start = Clock::now();
  const std::string startedAt = isoNow();
  RunOptions job = options;
  job.outputOverride = outDir / "job";
  job.images = false;
  std::size_t events = 0;
  job.approachObserver = [&](const ApproachEvent& e) {
    std::ostringstream state;
    state << std::setprecision(17) << e.request.state.tipDirection.transpose() << " / "
          << e.request.state.setupDirection.transpose();
    const auto key = std::make_pair(e.feature, state.str());
    const auto [it, fresh] = pipIds.emplace(key, pipIds.size());
    if (fresh) pipNames.push_back(e.feature);
    const std::size_t pip = it->second;
    planners[0].runs.push_back(makeRun(pip, e, e.result, e.seconds));
    for (std::size_t p = 1; p < planners.size(); ++p)
      for (int r = 0; r < runs; ++r) {
        const auto t = Clock::now();
        const ApproachResult out = planners[p].verifier->verify(e.request, Termination{});
        planners[p].runs.push_back(makeRun(pip, e, out, std::chrono::duration<double>(Clock::now() - t).count()));
      }
    progress.message("verification " + std::to_string(++events) + " (" + e.feature + ", point " + std::to_string(e.point) +
                     "): repeated by " + std::to_string(planners.size() - 1) + " planner(s)");
  };
  RunResult jobResult = runInspection(root, host, progress, job);
  const double total = std::chrono::duration<double>(Clock::now() - start).count();
  if (events == 0)
    throw Error(ErrorKind::Runtime, "the job made no approach verification to benchmark (no feature was planned)");

  // OMPL's benchmark log: one experiment, one "planner" per configuration, one run per
  // verification of a point (times the repeat count).
  std::ostringstream log;
  log << "Vantage version " << VANTAGE_VERSION << "\n"
      << "Experiment approach-verification " << root.source().file.filename().string() << "\n"
      << "3 experiment properties\n"
      << "pips INTEGER = " << pipIds.size() << "\n"
      << "verifications INTEGER = " << events << "\n"
      << "runs_per_verification INTEGER = " << runs << "\n"
      << "Running on " << hostName() << "\n"
      << "Starting at " << startedAt << "\n"
      << "<<<|\nThe approach verifications of the inspection job " << root.source().file.string()
      << " (approach plugin " << choice.name << "); each geometric_ planner repeats every one with the straight move off.\n|>>>\n"
      << "<<<|\n|>>>\n"
      << (choice.params.has("seed") ? choice.params.getInt("seed") : 0) << " is the random seed\n"
      << timeLimit << " seconds per run\n"
      << "0 MB per run\n"
      << runs << " runs per planner\n"
      << total << " seconds spent to collect the data\n"
      << "1 enum type\nstatus";
  for (auto s : kStatuses) log << '|' << toString(s);
  log << "\n" << planners.size() << " planners\n";
  nlohmann::json summary = nlohmann::json::array();
  std::cout << std::left << std::setw(44) << "planner" << std::right << std::setw(8) << "runs" << std::setw(9) << "solved"
            << std::setw(14) << "ms/point" << std::setw(14) << "ms/PIP" << std::setw(12) << "plan s" << "\n";
  for (const auto& p : planners) {
    log << p.name << "\n2 common properties\n"
        << "planner = " << p.planner << "\n"
        << "straight move first = " << (p.verifier ? "no" : "yes") << "\n"
        << "8 properties for each run\n"
        << "direct BOOLEAN\npip INTEGER\npoint INTEGER\nsolution length REAL\nsolution segments INTEGER\n"
        << "solved BOOLEAN\nstatus ENUM\ntime REAL\n"
        << p.runs.size() << " runs\n";
    std::vector<double> perPoint, perPip(pipIds.size(), 0.0);
    std::size_t solved = 0;
    double sum = 0;
    for (const auto& r : p.runs) {
      log << (r.direct ? 1 : 0) << "; " << r.pip << "; " << r.point << "; " << r.length << "; " << r.segments << "; "
          << (r.status == ApproachStatus::Verified ? 1 : 0) << "; " << statusIndex(r.status) << "; " << r.seconds << "; \n";
      perPoint.push_back(r.seconds);
      perPip[r.pip] += r.seconds / (p.verifier ? runs : 1);
      solved += r.status == ApproachStatus::Verified;
      sum += r.seconds;
    }
    log << ".\n";
    const double plan = sum / (p.verifier ? runs : 1);
    const double meanPoint = perPoint.empty() ? 0 : sum / static_cast<double>(perPoint.size());
    const double meanPip = plan / static_cast<double>(pipIds.size());
    std::cout << std::left << std::setw(44) << p.name << std::right << std::setw(8) << p.runs.size() << std::setw(9) << solved
              << std::fixed << std::setprecision(2) << std::setw(14) << 1e3 * meanPoint << std::setw(14) << 1e3 * meanPip
              << std::setw(12) << std::setprecision(3) << plan << "\n";
    std::cout.unsetf(std::ios::floatfield);
    summary.push_back({{"name", p.name},
                       {"planner", p.planner},
                       {"direct_first", p.verifier == nullptr},
                       {"runs", p.runs.size()},
                       {"solved", solved},
                       {"mean_ms_per_point", 1e3 * meanPoint},
                       {"median_ms_per_point", 1e3 * median(perPoint)},
                       {"max_ms_per_point", perPoint.empty() ? 0.0 : 1e3 * *std::max_element(perPoint.begin(), perPoint.end())},
                       {"mean_ms_per_pip", 1e3 * meanPip},
                       {"plan_seconds", plan}});
  }
  writeFileAtomically(folder.file("approach-bench.log"), log.str());
  nlohmann::json out = reportHeader("vantage.approach-bench/1", root);
  out.update(nlohmann::json{{"pips", pipNames},
                              {"verifications", events},
                              {"runs_per_verification", runs},
                              {"time_limit_s", timeLimit},
                              {"job_report", jobResult.report.string()},
                              {"note", "plan_seconds: the time each configuration needs for every verification the job made "
                                       "(the job's own verifier may stop at a PIP's first failing point; the planners "
                                       "repeat exactly those requests)"},
                              {"results", summary}});
  writeJson(folder.file("approach-bench.json"), out);
  RunResult rr;
  rr.report = outDir / "approach-bench.json";
  rr.summary = {{"task", "bench"}, {"results", summary.size()}};
  return rr;
}

}  // namespace vantage::app
