#include "OutputFolder.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <fstream>

#include "vantage/Error.h"
#include "vantage/Files.h"

namespace fs = std::filesystem;

namespace vantage::app {

namespace {

const char* kLock = ".vantage.lock";

[[noreturn]] void refuse(const fs::path& dir, const std::string& why) {
  throw Error(ErrorKind::Runtime, "the output folder " + dir.string() + " cannot be used: " + why);
}

/// A relative path of our own making: no "..", not absolute, no hidden component.
bool ours(const std::string& relative) {
  const fs::path p(relative);
  if (p.empty() || p.is_absolute()) return false;
  for (const auto& part : p) {
    const std::string s = part.string();
    if (s.empty() || s == ".." || s == "." || s[0] == '.') return false;
  }
  return true;
}

/// Why `dir` cannot take a run's outputs; empty when it can.
std::string outputFolderProblem(const fs::path& dir) {
  std::error_code ec;
  const auto st = fs::symlink_status(dir, ec);
  if (fs::is_symlink(st) && !fs::exists(dir, ec)) return "it is a link to nothing (" + fs::read_symlink(dir, ec).string() + ")";
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) return "it exists and is not a folder";
  fs::path probe = dir.empty() ? fs::path(".") : dir;
  while (!fs::exists(probe, ec)) {
    if (!probe.has_parent_path() || probe.parent_path() == probe) {
      probe = ".";
      break;
    }
    probe = probe.parent_path();
  }
  if (!fs::is_directory(probe, ec)) return probe.string() + " is not a folder";
  if (::access(probe.c_str(), W_OK | X_OK) != 0)
    return (probe == dir ? std::string("it") : probe.string()) + " is not writable (" + std::strerror(errno) + ")";
  return {};
}

}  // namespace

void checkOutputFolder(const fs::path& dir) {
  if (const std::string why = outputFolderProblem(dir); !why.empty()) refuse(dir, why);
}

OutputFolder::OutputFolder(fs::path dir) : dir_(std::move(dir)) {
  if (dir_.empty()) dir_ = ".";
  checkOutputFolder(dir_);
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) refuse(dir_, ec.message());
  const fs::path lock = dir_ / kLock;
  lock_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (lock_ < 0) refuse(dir_, std::string("cannot create ") + kLock + ": " + std::strerror(errno));
  if (::flock(lock_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    char buf[256] = {};
    const ssize_t n = ::pread(lock_, buf, sizeof buf - 1, 0);
    ::close(lock_);
    lock_ = -1;
    if (error == EWOULDBLOCK) {
      std::string who = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
      who.erase(std::remove(who.begin(), who.end(), '\n'), who.end());
      refuse(dir_, "another vantage run is writing to it" + (who.empty() ? std::string() : " (" + who + ")") +
                       "; wait for it to finish or choose another folder (--out)");
    }
    refuse(dir_, std::string("cannot lock it: ") + std::strerror(error));
  }
  const std::time_t now = std::time(nullptr);
  char when[32] = {};
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  const std::string me = "pid " + std::to_string(::getpid()) + ", started " + when + "\n";
  if (::ftruncate(lock_, 0) != 0 || ::pwrite(lock_, me.data(), me.size(), 0) < 0)
    refuse(dir_, std::string("cannot write ") + kLock + ": " + std::strerror(errno));

  // Temporaries of a run that was killed while writing: no run holds the lock, so none is live.
  for (const fs::path& folder : {dir_, dir_ / "cones", dir_ / "targets"}) {
    if (!fs::is_directory(folder, ec)) continue;
    for (const auto& entry : fs::directory_iterator(folder, ec))
      if (entry.path().filename().string().rfind(temporaryPrefix(), 0) == 0) fs::remove_all(entry.path(), ec);
  }

  // What the earlier run says of itself (its report lists its files).
  const fs::path report = dir_ / "report.json";
  if (fs::is_regular_file(fs::symlink_status(report, ec))) {
    earlier_ = {{"status", "unreadable"}, {"files", nlohmann::json::array()}};
    if (fs::file_size(report, ec) < (std::uintmax_t{256} << 20)) {
      std::ifstream is(report);
      const auto j = nlohmann::json::parse(is, nullptr, false);
      if (j.is_object()) {
        earlier_["status"] = j.value("status", "complete");
        if (j.contains("files") && j["files"].is_array())
          for (const auto& f : j["files"])
            if (f.is_string() && ours(f.get<std::string>())) earlier_["files"].push_back(f);
      }
    }
  }
}

OutputFolder::~OutputFolder() {
  if (lock_ >= 0) ::close(lock_);
}

fs::path OutputFolder::file(const std::string& relative) {
  const fs::path p = dir_ / relative;
  if (p.filename().string().size() > 255) refuse(dir_, "the file name " + p.filename().string() + " is longer than 255 bytes");
  std::error_code ec;
  if (p.has_parent_path() && p.parent_path() != dir_) {
    fs::create_directories(p.parent_path(), ec);
    if (ec) refuse(dir_, "cannot create " + p.parent_path().string() + ": " + ec.message());
  }
  if (std::find(written_.begin(), written_.end(), relative) == written_.end()) written_.push_back(relative);
  return p;
}

nlohmann::json OutputFolder::files() const {
  std::vector<std::string> sorted = written_;
  std::sort(sorted.begin(), sorted.end());
  return sorted;
}

std::vector<std::string> OutputFolder::earlierLeft() const {
  std::vector<std::string> left;
  if (earlier_.is_null()) return left;
  std::error_code ec;
  for (const auto& f : earlier_["files"]) {
    const std::string rel = f.get<std::string>();
    if (std::find(written_.begin(), written_.end(), rel) != written_.end()) continue;
    if (fs::exists(fs::symlink_status(dir_ / rel, ec))) left.push_back(rel);
  }
  return left;
}

void OutputFolder::removeEarlierLeft() {
  std::error_code ec;
  for (const auto& rel : earlierLeft()) fs::remove(dir_ / rel, ec);
}

fs::path OutputFolder::stage() {
  const fs::path p = dir_ / (std::string(temporaryPrefix()) + "export-" + std::to_string(stages_++));
  std::error_code ec;
  fs::remove_all(p, ec);
  fs::create_directory(p, ec);
  if (ec) refuse(dir_, "cannot create " + p.string() + ": " + ec.message());
  return p;
}

std::vector<fs::path> OutputFolder::adopt(const fs::path& staged, const std::vector<fs::path>& files, const std::string& who) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& f : files) {
    const fs::path rel = f.lexically_relative(staged);
    if (rel.empty() || !ours(rel.generic_string()) || !fs::is_regular_file(fs::symlink_status(staged / rel, ec))) {
      fs::remove_all(staged, ec);
      throw Error(ErrorKind::Plugin, "exporter '" + who + "' returned " + f.string() + ", which is not a file it wrote in " +
                                         staged.string());
    }
    const std::string name = rel.generic_string();
    if (std::find(written_.begin(), written_.end(), name) != written_.end() || name == "report.json" ||
        name == "report.html") {
      fs::remove_all(staged, ec);
      throw Error(ErrorKind::Config, "exporter '" + who + "' writes " + name +
                                         ", a file this job writes itself; give the exporter another file name");
    }
  }
  for (const auto& f : files) {
    const std::string name = f.lexically_relative(staged).generic_string();
    const fs::path target = file(name);
    if (::rename((staged / name).c_str(), target.c_str()) != 0) {
      const int error = errno;
      fs::remove_all(staged, ec);
      refuse(dir_, "cannot move " + name + " into place: " + std::strerror(error));
    }
    out.push_back(target);
  }
  fs::remove_all(staged, ec);
  return out;
}

nlohmann::json OutputFolder::replacedByPartial() {
  if (earlier_.is_null()) return nullptr;
  std::vector<std::string> left;
  std::error_code ec;
  for (const auto& rel : earlierLeft()) {
    if (rel == "report.json") continue;
    if (rel == "report.html") {
      fs::remove(dir_ / rel, ec);
      continue;
    }
    left.push_back(rel);
  }
  return {{"status", earlier_["status"]},
          {"note", "this partial report replaced the earlier run's report.json (and its report.html); the files_left "
                   "are the earlier run's"},
          {"files_left", left}};
}

}  // namespace vantage::app
