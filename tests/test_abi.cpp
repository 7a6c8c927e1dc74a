// The plugin ABI kept honest: the layout of every vocabulary type that crosses the plugin
// boundary is pinned in tests/abi/layout.txt for the current kAbiVersion, and the host's
// comparison of build records names what differs (docs/plugins.md, "ABI").
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>

#include "support/Run.h"
#include "vantage/PluginLibrary.h"

using namespace vantage;
using vantage::test::sourceDir;

namespace {

std::string hex(std::uint64_t v) {
  std::ostringstream s;
  s << std::hex << v;
  return s.str();
}

/// The platform a record is for: the layouts below hold only there.
std::string platform() {
#if defined(__x86_64__)
  const std::string arch = "x86_64";
#elif defined(__aarch64__)
  const std::string arch = "aarch64";
#else
  const std::string arch = "other";
#endif
  return arch + " stringabi=" + std::to_string(vantage::abi::kStringAbi) + " eigenalign=" + std::to_string(EIGEN_MAX_STATIC_ALIGN_BYTES);
}

/// The record this build would write: one line per type, "name size align members".
std::string currentRecord() {
  std::string text = "platform " + platform() + "\nabi " + std::to_string(kAbiVersion) + "\n";
  for (const auto& t : vantage::abi::kTypes)
    text += std::string(t.name) + " " + std::to_string(t.size) + " " + std::to_string(t.align) + " " + hex(t.members) + "\n";
  return text;
}

struct Recorded {
  std::string platform;
  int abi = 0;
  std::map<std::string, std::string> types;  ///< name -> "size align members"
};

Recorded readRecord(const std::filesystem::path& file) {
  std::ifstream in(file);
  Recorded r;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (line.rfind("platform ", 0) == 0) {
      r.platform = line.substr(9);
    } else if (line.rfind("abi ", 0) == 0) {
      r.abi = std::stoi(line.substr(4));
    } else {
      // The name may hold spaces (template arguments); the last three fields are the numbers.
      std::size_t at = line.size();
      for (int k = 0; k < 3; ++k) at = line.rfind(' ', at - 1);
      r.types[line.substr(0, at)] = line.substr(at + 1);
    }
  }
  return r;
}

}  // namespace

TEST(Abi, TheVocabularyLayoutIsTheOneRecordedForThisAbiVersion) {
  const auto file = sourceDir() / "tests/abi/layout.txt";
  const Recorded rec = readRecord(file);
  ASSERT_FALSE(rec.types.empty()) << file << " holds no layout";
  if (rec.platform != platform())
    GTEST_SKIP() << "the record is for " << rec.platform << ", this is " << platform() << "; its layout:\n" << currentRecord();
  std::vector<std::string> changed;
  for (const auto& t : vantage::abi::kTypes) {
    const std::string now = std::to_string(t.size) + " " + std::to_string(t.align) + " " + hex(t.members);
    const auto it = rec.types.find(t.name);
    if (it == rec.types.end())
      changed.push_back(std::string(t.name) + ": not recorded");
    else if (it->second != now)
      changed.push_back(std::string(t.name) + ": " + it->second + " recorded, " + now + " now");
  }
  for (const auto& [name, layout] : rec.types) {
    bool listed = false;
    for (const auto& t : vantage::abi::kTypes) listed = listed || name == t.name;
    if (!listed) changed.push_back(name + ": recorded, no longer listed");
  }
  std::string list;
  for (const auto& c : changed) list += "  " + c + "\n";
  if (rec.abi == kAbiVersion) {
    EXPECT_TRUE(changed.empty()) << "the layout of vocabulary types changed while kAbiVersion stayed " << kAbiVersion
                                 << ":\n" << list
                                 << "plugins built before would load and read it wrongly: bump kAbiVersion "
                                    "(vantage/Plugin.h) and record the new layout in tests/abi/layout.txt:\n"
                                 << currentRecord();
  } else {
    ADD_FAILURE() << "kAbiVersion is " << kAbiVersion << ", tests/abi/layout.txt records ABI " << rec.abi
                  << "; record this build's layout there:\n" << currentRecord();
  }
}

TEST(Abi, EveryListedTypeHasItsOwnName) {
  std::map<std::string, int> seen;
  for (const auto& t : vantage::abi::kTypes) EXPECT_EQ(++seen[t.name], 1) << t.name << " is listed twice";
  EXPECT_GT(vantage::abi::kBuild.typeCount, 40u);
}

namespace {
struct Before {
  double a;
  int b;
  int c;
};
struct Swapped {
  double a;
  int c;
  int b;
};
struct Grown {
  double a;
  int b;
  int c;
  double d;
};
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Winvalid-offsetof"
constexpr vantage::abi::TypeLayout kBefore = VANTAGE_ABI_TYPE(Before, a, b, c);
constexpr vantage::abi::TypeLayout kSwapped = VANTAGE_ABI_TYPE(Swapped, a, b, c);
constexpr vantage::abi::TypeLayout kGrown = VANTAGE_ABI_TYPE(Grown, a, b, c);
#pragma GCC diagnostic pop
}  // namespace

TEST(Abi, TheFingerprintSeesReorderedAndAddedMembers) {
  EXPECT_EQ(kBefore.size, kSwapped.size);
  EXPECT_NE(kBefore.members, kSwapped.members) << "two members that swapped places";
  EXPECT_EQ(kBefore.members, kGrown.members);
  EXPECT_NE(kBefore.size, kGrown.size) << "a member added at the end";
}

TEST(Abi, ARecordThatDiffersIsRefusedNamingWhatDiffers) {
  EXPECT_EQ(vantage::abi::compare(vantage::abi::kBuild, vantage::abi::kBuild), "");

  std::vector<vantage::abi::TypeLayout> types(vantage::abi::kTypes, vantage::abi::kTypes + vantage::abi::kBuild.typeCount);
  vantage::abi::BuildRecord theirs = vantage::abi::kBuild;
  theirs.types = types.data();
  auto body = std::find_if(types.begin(), types.end(), [](const vantage::abi::TypeLayout& t) { return std::string(t.name) == "Body"; });
  ASSERT_NE(body, types.end());
  body->members ^= 1;
  std::string why = vantage::abi::compare(vantage::abi::kBuild, theirs);
  EXPECT_NE(why.find("the layout of 1 vocabulary type differs: Body (its members lie at other offsets)"), std::string::npos) << why;

  body->size += 8;
  why = vantage::abi::compare(vantage::abi::kBuild, theirs);
  EXPECT_NE(why.find("Body (" + std::to_string(body->size) + " bytes"), std::string::npos) << why;

  theirs.typeCount -= 1;  // the last type missing from the library's record
  why = vantage::abi::compare(vantage::abi::kBuild, theirs);
  EXPECT_NE(why.find(std::string(vantage::abi::kTypes[vantage::abi::kBuild.typeCount - 1].name) + " (not in the library's record)"),
            std::string::npos)
      << why;

  vantage::abi::BuildRecord other = vantage::abi::kBuild;
  other.cxxAbi = 1002;  // what clang says: alone no reason to refuse (GCC and clang agree on layouts)
  EXPECT_EQ(vantage::abi::compare(vantage::abi::kBuild, other), "");
  other.stdlib = 2;
  other.eigenAlign = 32;
  other.compiler = "clang version 99";
  why = vantage::abi::compare(vantage::abi::kBuild, other);
  for (const char* says : {"C++ standard library libc++ in the library, libstdc++ here", "EIGEN_MAX_STATIC_ALIGN_BYTES) 32 bytes",
                           "clang version 99, C++ ABI 1002"})
    EXPECT_NE(why.find(says), std::string::npos) << says << " in: " << why;

  vantage::abi::BuildRecord shortRecord = vantage::abi::kBuild;
  shortRecord.recordSize = 8;
  EXPECT_NE(vantage::abi::compare(vantage::abi::kBuild, shortRecord).find("build record is 8 bytes"), std::string::npos);
}
