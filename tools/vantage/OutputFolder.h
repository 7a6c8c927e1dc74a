#pragma once
// A job's output folder (docs/cli.md, "Outputs"): checked before the work starts, locked for one
// run, every file written whole (writeFileAtomically) and recorded, exporters' files moved in
// without overwriting the job's own, and an earlier run's leftovers removed or named.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace vantage::app {

/// Checks, without changing anything, that `dir` can take a run's outputs (validate makes this
/// check; OutputFolder makes it too): an Error (Runtime, exit 1) naming the folder when it is a
/// file, a dangling link, or the nearest folder that exists is not writable.
void checkOutputFolder(const std::filesystem::path& dir);

class OutputFolder {
 public:
  /// Creates `dir` if needed and locks it (`.vantage.lock`, released when the process ends);
  /// throws Error (Runtime, exit 1) naming the folder when it cannot be used or another run holds
  /// it (naming that run's pid and start). Removes the temporaries a killed run left and reads
  /// what the earlier run's report.json says of itself.
  explicit OutputFolder(std::filesystem::path dir);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  const std::filesystem::path& dir() const noexcept { return dir_; }
  /// The path of a file of this run, `relative` to the folder ("cones/a_gac.png"): creates its
  /// subfolder and records the file for the report's `files`.
  std::filesystem::path file(const std::string& relative);
  /// This run's files so far, relative, sorted.
  nlohmann::json files() const;
  /// The earlier run's report here: {"status", "files"} (null when there was none).
  const nlohmann::json& earlier() const noexcept { return earlier_; }
  /// The earlier run's files (as its report listed them) still here and not written by this run.
  std::vector<std::string> earlierLeft() const;
  /// After a finished run: removes earlierLeft() (the cones of features no longer planned, ...).
  void removeEarlierLeft();
  /// An empty folder inside this one for an exporter to write into; adopt() moves its files in.
  std::filesystem::path stage();
  /// Moves the staged files into the folder under their names and removes the stage; a name this
  /// run wrote already (report.json, a picture) or one another exporter took is an Error naming
  /// `who`, and nothing of theirs replaces it. Returns the files' final paths.
  std::vector<std::filesystem::path> adopt(const std::filesystem::path& staged, const std::vector<std::filesystem::path>& files,
                                           const std::string& who);
  /// What a stopped run's partial report says of the earlier output: {"status", "files_left"},
  /// null when there was none; removes the earlier report.html (it described the report this
  /// partial one replaces).
  nlohmann::json replacedByPartial();

 private:
  std::filesystem::path dir_;
  int lock_ = -1;
  std::vector<std::string> written_;
  nlohmann::json earlier_;
  int stages_ = 0;
};

}  // namespace vantage::app
