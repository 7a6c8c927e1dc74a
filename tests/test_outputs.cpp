// Durable outputs (docs/cli.md, "Outputs"): every file is whole or absent, a symlink is never
// followed, one run per folder, an earlier run's leftovers are removed or named, exporters cannot
// replace the job's files, and the folder and file names are checked before any work.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>


#include "OutputFolder.h"
#include "support/Run.h"
#include "support/TempConfig.h"
#include "vantage/Files.h"

using namespace vantage;
using namespace vantage::test;
namespace fs = std::filesystem;

namespace {

std::string config(const std::string& features, const std::string& extra = "") {
  return "task: inspection\nscene:\n  bodies:\n    - {name: part, box: {min: [0, 0, 0], max: [10, 10, 10]}, role: workpiece}\n"
         "features:\n" + features + "accessibility: {plugin: raster, params: {resolution: 16}}\n" + extra;
}
const std::string kTwo = "  - {name: top, points: [[5, 5, 10]], normals: [[0, 0, 1]]}\n"
                         "  - {name: side, points: [[10, 5, 5]], normals: [[1, 0, 0]]}\n";

std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> found;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().rfind(temporaryPrefix(), 0) == 0) found.push_back(e.path().string());
  return found;
}

TEST(AtomicFile, AFailedWriteLeavesTheEarlierFileAndNoTemporary) {
  TempDir dir;
  const fs::path f = dir.path() / "a.json";
  writeFileAtomically(f, "first\n");
  // The file size limit makes write() fail part of the way through, as a full disk does.
  const pid_t child = ::fork();
  if (child == 0) {
    ::signal(SIGXFSZ, SIG_IGN);
    struct rlimit lim {4096, 4096};
    ::setrlimit(RLIMIT_FSIZE, &lim);
    try {
      writeFileAtomically(f, std::string(100000, 'x'));
      ::_exit(0);
    } catch (const Error& e) {
      ::_exit(std::string(e.what()).find("File too large") != std::string::npos ? 7 : 8);
    }
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_EQ(WEXITSTATUS(status), 7);
  EXPECT_EQ(readText(f), "first\n");
  EXPECT_TRUE(temporaries(dir.path()).empty());
}

TEST(AtomicFile, ASymlinkIsReplacedNotFollowed) {
  TempDir dir;
  const fs::path victim = dir.path() / "victim.txt", link = dir.path() / "report.json";
  dir.write("victim.txt", "precious\n");
  fs::create_symlink(victim, link);
  writeFileAtomically(link, "{}\n");
  EXPECT_EQ(readText(victim), "precious\n");
  EXPECT_FALSE(fs::is_symlink(link));
  EXPECT_EQ(readText(link), "{}\n");
}

TEST(Outputs, ARunOverASymlinkedReportWritesItsOwnFile) {
  TempDir dir;
  dir.write("victim.txt", "precious\n");
  fs::create_directories(dir.path() / "out");
  fs::create_symlink(dir.path() / "victim.txt", dir.path() / "out/report.json");
  const auto cfg = dir.write("c.yaml", config(kTwo, "output: {images: false}\n"));
  const Cli r = cli("run " + cfg.string() + " --quiet --out " + (dir.path() / "out").string());
  ASSERT_EQ(r.exit, 0) << r.out;
  EXPECT_EQ(readText(dir.path() / "victim.txt"), "precious\n");
  EXPECT_EQ(readJson(dir.path() / "out/report.json").at("features").size(), 2u);
}

TEST(Outputs, AFullDiskLeavesTheEarlierReportWhole) {
  TempDir dir;
  const auto cfg = dir.write("c.yaml", config(kTwo));
  const std::string out = (dir.path() / "out").string();
  ASSERT_EQ(cli("run " + cfg.string() + " --quiet --out " + out).exit, 0);
  const std::string before = readText(dir.path() / "out/report.json"), html = readText(dir.path() / "out/report.html");
  // 16 KiB per file: the pictures and the report do not fit (bash's ulimit -f counts 1 KiB blocks).
  const std::string cmd = "bash -c 'trap \"\" XFSZ; ulimit -f 16; exec " + std::string(VANTAGE_BINARY_DIR) +
                          "/bin/vantage run " + cfg.string() + " --quiet --out " + out + "' 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string text;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) text += buf;
  const int status = pclose(p);
  EXPECT_EQ(WEXITSTATUS(status), 1) << text;
  EXPECT_NE(text.find("cannot write"), std::string::npos) << text;
  EXPECT_NE(text.find("File too large"), std::string::npos) << text;
  EXPECT_EQ(readText(dir.path() / "out/report.json"), before);
  EXPECT_EQ(readText(dir.path() / "out/report.html"), html);
  EXPECT_TRUE(temporaries(dir.path() / "out").empty());
}

// A real full disk: a 40 KiB tmpfs holds a run without pictures, not one with them (ENOSPC). Needs
// the right to mount (root in CI's container); skipped where there is none. Without the 3-D view
// (its script alone is 800 KB), so that the pictures make the difference.
TEST(Outputs, ARealFullDiskLeavesTheEarlierReportWhole) {
  TempDir dir;
  const fs::path mnt = dir.path() / "small";
  fs::create_directories(mnt);
  if (std::system(("mount -t tmpfs -o size=40k tmpfs " + mnt.string() + " 2>/dev/null").c_str()) != 0)
    GTEST_SKIP() << "cannot mount a small file system here";
  struct Unmount {
    fs::path p;
    ~Unmount() { (void)std::system(("umount " + p.string()).c_str()); }
  } unmount{mnt};
  const auto cfg = dir.write("c.yaml", config(kTwo, "output: {viewer: false}\n"));
  ASSERT_EQ(cli("run " + cfg.string() + " --quiet --no-images --out " + mnt.string()).exit, 0);
  const std::string before = readText(mnt / "report.json");
  const Cli r = cli("run " + cfg.string() + " --quiet --out " + mnt.string());
  EXPECT_EQ(r.exit, 1) << r.out;
  EXPECT_NE(r.out.find("No space left on device (the earlier file, if any, is unchanged)"), std::string::npos) << r.out;
  EXPECT_EQ(readText(mnt / "report.json"), before);
  EXPECT_TRUE(temporaries(mnt).empty());
}

TEST(Outputs, AKilledRunNeverLeavesAPartialReport) {
  // SIGKILL at times spread over a run: report.json is always the earlier whole one or the new
  // whole one, and the next run removes the temporaries a kill left.
  TempDir dir;
  std::string features;
  for (int i = 0; i < 12; ++i) features += "  - {name: f" + std::to_string(i) + ", points: [[5, 5, 10]], normals: [[0, 0, 1]]}\n";
  const auto cfg = dir.write("c.yaml", config(features));
  const std::string out = (dir.path() / "out").string();
  ASSERT_EQ(cli("run " + cfg.string() + " --quiet --out " + out).exit, 0);
  for (double at : {0.05, 0.15, 0.3, 0.5, 0.8, 1.2}) {
    std::ostringstream t;
    t << at;
    const Cli r = cli("run " + cfg.string() + " --quiet --out " + out + " & sleep " + t.str() + "; kill -9 $! 2>/dev/null; wait");
    const json report = readJson(dir.path() / "out/report.json");
    EXPECT_EQ(report.at("features").size(), 12u) << "killed at " << at << " s";
  }
  dir.write("out/.vantage-tmp-report.json.abcdef", "half a rep");
  ASSERT_EQ(cli("run " + cfg.string() + " --quiet --out " + out).exit, 0);
  EXPECT_TRUE(temporaries(dir.path() / "out").empty());
}

TEST(Outputs, OneRunAtATimePerFolder) {
  TempDir dir;
  const auto cfg = dir.write("c.yaml", config(kTwo, "output: {images: false}\n"));
  app::OutputFolder held(dir.path() / "out");  // another run, in the middle of its work
  // Refused, not waited for: a run that waited for the folder would be killed here (exit 124).
  const Cli r = cli("run " + cfg.string() + " --quiet --out " + (dir.path() / "out").string(), 120);
  EXPECT_EQ(r.exit, 1) << r.out;
  EXPECT_NE(r.out.find("another vantage run is writing to it (pid " + std::to_string(::getpid())), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir.path() / "out/report.json"));
}

TEST(Outputs, ALaterRunRemovesWhatTheEarlierOneWroteAndItDoesNot) {
  TempDir dir;
  const std::string out = (dir.path() / "out").string();
  ASSERT_EQ(cli("run " + dir.write("a.yaml", config(kTwo)).string() + " --quiet --out " + out).exit, 0);
  EXPECT_TRUE(fs::exists(dir.path() / "out/cones/side_gac.png"));
  dir.write("out/notes.txt", "mine\n");  // not the run's: left alone
  ASSERT_EQ(cli("run " + dir.write("b.yaml", config("  - {name: top, points: [[5, 5, 10]], normals: [[0, 0, 1]]}\n")).string() +
                " --quiet --out " + out).exit, 0);
  EXPECT_FALSE(fs::exists(dir.path() / "out/cones/side_gac.png")) << "a cone of a feature no longer planned";
  EXPECT_TRUE(fs::exists(dir.path() / "out/cones/top_gac.png"));
  EXPECT_EQ(readText(dir.path() / "out/notes.txt"), "mine\n");
  const json files = readJson(dir.path() / "out/report.json").at("files");
  EXPECT_NE(std::find(files.begin(), files.end(), "cones/top_map.png"), files.end()) << files;
  EXPECT_NE(std::find(files.begin(), files.end(), "report.html"), files.end()) << files;
}

TEST(Outputs, AStoppedRunSaysWhatItReplaced) {
  TempDir dir;
  const auto cfg = sourceDir() / "configs/examples/tslot-approach.yaml";
  app::RunOptions opt;
  opt.outputOverride = dir.path() / "out";
  ASSERT_NO_THROW(app::runConfig(cfg, host(), NullProgress::instance(), opt));
  ASSERT_TRUE(fs::exists(dir.path() / "out/report.html"));
  opt.images = false;
  opt.approachObserver = [](const app::ApproachEvent&) { Termination::interrupt(); };
  EXPECT_THROW(app::runConfig(cfg, host(), NullProgress::instance(), opt), InterruptedError);
  Termination::clearInterrupt();
  const json part = readJson(dir.path() / "out/report.json");
  EXPECT_EQ(part.at("status"), "interrupted");
  EXPECT_EQ(part.at("earlier_run").at("status"), "complete");
  const json left = part["earlier_run"].at("files_left");
  EXPECT_NE(std::find(left.begin(), left.end(), "plan.png"), left.end()) << left;
  EXPECT_FALSE(fs::exists(dir.path() / "out/report.html")) << "the earlier report's page stays beside a partial report";
}

TEST(Outputs, TheFolderAndTheFileNamesAreCheckedBeforeAnyWork) {
  TempDir dir;
  const auto cfg = dir.write("c.yaml", config(kTwo, "output: {images: false}\n"));
  dir.write("file", "not a folder\n");
  for (const std::string cmd : {"run ", "validate "}) {
    const Cli r = cli(cmd + dir.write("f.yaml", config(kTwo, "output: {dir: " + (dir.path() / "file").string() + "}\n")).string());
    EXPECT_EQ(r.exit, 1) << cmd << r.out;
    EXPECT_NE(r.out.find("exists and is not a folder"), std::string::npos) << r.out;
  }
  if (::geteuid() != 0) {  // root writes anywhere
    fs::create_directories(dir.path() / "ro");
    ::chmod((dir.path() / "ro").c_str(), 0555);
    const Cli r = cli("run " + cfg.string() + " --quiet --out " + (dir.path() / "ro/out").string());
    ::chmod((dir.path() / "ro").c_str(), 0755);
    EXPECT_EQ(r.exit, 1) << r.out;
    EXPECT_NE(r.out.find("is not writable"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("[accessibility]"), std::string::npos) << "the work started: " << r.out;
  }
  const Cli same = cli("validate " + dir.write("s.yaml", config("  - {name: a/b, points: [[5, 5, 10]]}\n"
                                                                "  - {name: a_b, points: [[5, 5, 10]]}\n")).string());
  EXPECT_EQ(same.exit, 3) << same.out;
  EXPECT_NE(same.out.find("s.yaml:7"), std::string::npos) << same.out;
  EXPECT_NE(same.out.find("'a/b' and 'a_b' would write the same picture files"), std::string::npos) << same.out;
  const Cli longName = cli("validate " + dir.write("l.yaml", config("  - {name: " + std::string(300, 'n') +
                                                                    ", points: [[5, 5, 10]]}\n")).string());
  EXPECT_EQ(longName.exit, 3) << longName.out;
  EXPECT_NE(longName.out.find("at most 200 bytes; this one has 300"), std::string::npos) << longName.out;
}

TEST(Outputs, AnExporterCannotReplaceTheReport) {
  TempDir dir;
  const auto cfg = dir.write("c.yaml", config(kTwo, "output: {images: false}\nexports:\n  - {plugin: dmis, params: {file: report.json}}\n"));
  const Cli r = cli("validate " + cfg.string());
  EXPECT_EQ(r.exit, 3) << r.out;
  EXPECT_NE(r.out.find("'report.json' is written by the job"), std::string::npos) << r.out;
  const auto two = dir.write("two.yaml", config(kTwo, "exports:\n  - {plugin: dmis, params: {file: a.dmi}}\n"
                                                      "  - {plugin: dmis, params: {file: a.dmi}}\n"));
  const Cli r2 = cli("validate " + two.string());
  EXPECT_EQ(r2.exit, 3) << r2.out;
  EXPECT_NE(r2.out.find("is written by exporter 'dmis' (exports entry 1)"), std::string::npos) << r2.out;
}

// The folder's own guarantee, whatever an exporter returns.
TEST(Outputs, AdoptRefusesANameTheJobWrote) {
  TempDir dir;
  app::OutputFolder out(dir.path() / "out");
  writeFileAtomically(out.file("report.json"), "{}\n");
  const fs::path stage = out.stage();
  writeFileAtomically(stage / "report.json", "evil\n");
  try {
    out.adopt(stage, {stage / "report.json"}, "sneaky");
    ADD_FAILURE() << "adopted a file over the report";
  } catch (const Error& e) {
    EXPECT_EQ(e.exitCode(), 3);
    EXPECT_NE(std::string(e.what()).find("exporter 'sneaky' writes report.json"), std::string::npos) << e.what();
  }
  EXPECT_EQ(readText(dir.path() / "out/report.json"), "{}\n");
  EXPECT_FALSE(fs::exists(stage));
}

TEST(Outputs, TheConfigCanLeaveTheThreeDViewOut) {
  // output.viewer: false leaves the viewer's script and data out of report.html and says so; a
  // value that is not a boolean is an error naming the key.
  TempDir dir;
  const auto off = dir.write("off.yaml", config(kTwo, "output: {viewer: false}\n"));
  ASSERT_EQ(cli("run " + off.string() + " --quiet --no-images --out " + (dir.path() / "off").string()).exit, 0);
  const std::string html = readText(dir.path() / "off/report.html");
  EXPECT_NE(html.find("No 3-D view: the config leaves it out (output.viewer: false)."), std::string::npos);
  EXPECT_EQ(html.find("vantage-viewer-data"), std::string::npos);
  const auto on = dir.write("on.yaml", config(kTwo));
  ASSERT_EQ(cli("run " + on.string() + " --quiet --no-images --out " + (dir.path() / "on").string()).exit, 0);
  EXPECT_NE(readText(dir.path() / "on/report.html").find("vantage-viewer-data"), std::string::npos);
  const auto bad = dir.write("bad.yaml", config(kTwo, "output: {viewer: 3}\n"));
  const Cli r = cli("run " + bad.string() + " --quiet --out " + (dir.path() / "bad").string());
  EXPECT_EQ(r.exit, 3) << r.out;  // a configuration error (docs/cli.md)
  EXPECT_NE(r.out.find("'output.viewer': expected true or false, got '3'"), std::string::npos) << r.out;
}

}  // namespace
