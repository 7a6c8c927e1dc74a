#include <algorithm>
#include <cstring>
#include <cstdlib>
#include <map>
#include <sstream>

#include <dlfcn.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>

#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>

#include "vantage/Accessibility.h"
#include "vantage/Approach.h"
#include "vantage/Cone.h"
#include "vantage/Exporter.h"
#include "vantage/MeshLoader.h"
#include "vantage/PluginHost.h"
#include "vantage/PluginLibrary.h"
#include "vantage/Probe.h"
#include "vantage/SetCover.h"
#include "vantage/Visibility.h"

namespace fs = std::filesystem;

namespace vantage::abi {

std::string compare(const BuildRecord& ours, const BuildRecord& theirs) {
  if (theirs.recordSize < offsetof(BuildRecord, typeCount) + sizeof(theirs.typeCount))
    return "its build record is " + std::to_string(theirs.recordSize) + " bytes, this host reads " +
           std::to_string(sizeof(BuildRecord));
  std::vector<std::string> why;
  auto stdlibName = [](int id) -> std::string {
    return id == 1 ? "libstdc++" : id == 2 ? "libc++" : "another standard library";
  };
  if (theirs.stdlib != ours.stdlib)
    why.push_back("C++ standard library " + stdlibName(theirs.stdlib) + " in the library, " + stdlibName(ours.stdlib) +
                  " here");
  if (theirs.stringAbi != ours.stringAbi)
    why.push_back("std::string ABI (_GLIBCXX_USE_CXX11_ABI) " + std::to_string(theirs.stringAbi) + " in the library, " +
                  std::to_string(ours.stringAbi) + " here");
  if (theirs.eigenAlign != ours.eigenAlign)
    why.push_back("Eigen's static alignment (EIGEN_MAX_STATIC_ALIGN_BYTES) " + std::to_string(theirs.eigenAlign) +
                  " bytes in the library, " + std::to_string(ours.eigenAlign) +
                  " here (another -march, e.g. -mavx, changes it)");
  auto describe = [](const TypeLayout& t) {
    return std::to_string(t.size) + " bytes, " + std::to_string(t.align) + "-aligned";
  };
  std::vector<std::string> types;
  for (std::uint32_t i = 0; i < ours.typeCount; ++i) {
    const TypeLayout& o = ours.types[i];
    const TypeLayout* t = nullptr;
    for (std::uint32_t j = 0; j < theirs.typeCount && !t; ++j)
      if (theirs.types[j].name && std::strcmp(theirs.types[j].name, o.name) == 0) t = &theirs.types[j];
    if (!t)
      types.push_back(std::string(o.name) + " (not in the library's record)");
    else if (t->size != o.size || t->align != o.align)
      types.push_back(std::string(o.name) + " (" + describe(*t) + " in the library, " + describe(o) + " here)");
    else if (t->members != o.members)
      types.push_back(std::string(o.name) + " (its members lie at other offsets)");
  }
  if (!types.empty()) {
    std::string text = "the layout of " + std::to_string(types.size()) + " vocabulary type" + (types.size() > 1 ? "s" : "") +
                       " differs: ";
    for (std::size_t i = 0; i < types.size() && i < 4; ++i) text += (i ? ", " : "") + types[i];
    if (types.size() > 4) text += " and " + std::to_string(types.size() - 4) + " more";
    why.push_back(text);
  }
  if (why.empty()) return {};
  std::string text;
  for (std::size_t i = 0; i < why.size(); ++i) text += (i ? "; " : "") + why[i];
  return text + " (the library was built by " + (theirs.compiler ? theirs.compiler : "an unnamed compiler") +
         ", C++ ABI " + std::to_string(theirs.cxxAbi) + "; this host by " + ours.compiler + ", C++ ABI " +
         std::to_string(ours.cxxAbi) + ")";
}

}  // namespace vantage::abi

namespace vantage {

const char* toString(LoadState state) {
  switch (state) {
    case LoadState::Loaded: return "loaded";
    case LoadState::NotLoadable: return "not-loadable";
    case LoadState::NotAPlugin: return "not-a-plugin";
    case LoadState::AbiMismatch: return "abi-mismatch";
    case LoadState::InterfaceMismatch: return "interface-mismatch";
    case LoadState::ManifestError: return "manifest-error";
    case LoadState::Duplicate: return "duplicate";
    case LoadState::Untrusted: return "untrusted";
  }
  return "?";
}

std::string interfaceIdForKind(const std::string& kind) {
  static const std::map<std::string, std::string> ids = {
      {MeshLoader::kKind, MeshLoader::kInterfaceId},
      {ConeRepresentation::kKind, ConeRepresentation::kInterfaceId},
      {AccessibilityBackend::kKind, AccessibilityBackend::kInterfaceId},
      {ProbeModel::kKind, ProbeModel::kInterfaceId},
      {VisibilityBackend::kKind, VisibilityBackend::kInterfaceId},
      {SetCoverSolver::kKind, SetCoverSolver::kInterfaceId},
      {ApproachVerifier::kKind, ApproachVerifier::kInterfaceId},
      {PlanExporter::kKind, PlanExporter::kInterfaceId},
  };
  auto it = ids.find(kind);
  return it == ids.end() ? std::string() : it->second;
}

struct PluginHost::Library {
  boost::dll::shared_library library;
  const PluginManifest* manifest = nullptr;
  fs::path file;
};

PluginHost::PluginHost() { searchPath_ = defaultSearchPath(); }

PluginHost::~PluginHost() {
  // Entries reference factories inside the libraries; drop them before the libraries.
  entries_.clear();
  libraries_.clear();
}

std::vector<fs::path> PluginHost::defaultSearchPath() {
  std::vector<fs::path> paths;
  boost::system::error_code ec;
  const auto exe = boost::dll::program_location(ec);
  if (!ec) paths.push_back((fs::path(exe.string()).parent_path() / ".." / "lib" / "vantage" / "plugins").lexically_normal());
  if (const char* env = std::getenv("VANTAGE_PLUGIN_PATH")) {
    std::stringstream ss(env);
    std::string item;
    while (std::getline(ss, item, ':'))
      if (!item.empty()) paths.emplace_back(item);
  }
  const fs::path list = userTrustFile();
  std::error_code listEc;
  if (!list.empty() && fs::is_regular_file(list, listEc)) {
    std::ifstream is(list);
    std::string line;
    while (std::getline(is, line)) {
      line = line.substr(0, line.find('#'));
      const auto b = line.find_first_not_of(" \t\r"), e = line.find_last_not_of(" \t\r");
      if (b == std::string::npos) continue;
      fs::path folder = line.substr(b, e - b + 1);
      if (folder.is_relative()) folder = list.parent_path() / folder;
      paths.push_back(folder.lexically_normal());
    }
  }
  return paths;
}

fs::path PluginHost::userTrustFile() {
  if (const char* xdg = std::getenv("XDG_CONFIG_HOME"); xdg && *xdg) return fs::path(xdg) / "vantage" / "plugin-path";
  if (const char* home = std::getenv("HOME"); home && *home) return fs::path(home) / ".config" / "vantage" / "plugin-path";
  return {};
}

void PluginHost::addSearchPath(const fs::path& folder) {
  if (std::find(searchPath_.begin(), searchPath_.end(), folder) == searchPath_.end()) searchPath_.push_back(folder);
}

bool PluginHost::trusts(const fs::path& folder) const {
  std::error_code ec;
  const fs::path wanted = fs::weakly_canonical(folder, ec);
  if (ec) return false;
  for (const auto& p : searchPath_) {
    const fs::path have = fs::weakly_canonical(p, ec);
    if (!ec && have == wanted) return true;
  }
  return false;
}

std::string PluginHost::untrustedBecause(const fs::path& file) {
  auto octal = [](mode_t mode) {
    std::ostringstream ss;
    ss << std::oct << (mode & 07777);
    return ss.str();
  };
  auto check = [&](const fs::path& p, bool folder) -> std::string {
    struct stat st {};
    if (::stat(p.c_str(), &st) != 0) return {};  // loading reports what is missing
    const std::string what = folder ? "its folder " + p.string() : p.string();
    if (st.st_uid != 0 && st.st_uid != ::geteuid())
      return what + " belongs to another user (uid " + std::to_string(st.st_uid) + "); only this user's and root's code is loaded";
    const bool othersWrite = (st.st_mode & S_IWOTH) != 0;
    if (othersWrite && (!folder || (st.st_mode & S_ISVTX) == 0))
      return what + " is writable by other users (mode " + octal(st.st_mode) + "), so anyone could replace the code: chmod o-w " +
             p.string();
    return {};
  };
  const fs::path canonical = fs::weakly_canonical(file);
  if (auto why = check(canonical, false); !why.empty()) return why;
  return check(canonical.parent_path(), true);
}

void PluginHost::discover() {
  for (const auto& folder : searchPath_) {
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) continue;
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(folder, ec)) {
      const std::string name = entry.path().filename().string();
      if (name.rfind("vantage_plugin_", 0) == 0 && entry.path().extension() == ".so") files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    for (const auto& f : files) loadFile(f);
  }
}

void PluginHost::loadFile(const fs::path& file) {
  const fs::path canonical = fs::weakly_canonical(file);
  for (const auto& lib : libraries_)
    if (lib->file == canonical) return;
  for (const auto& rec : records_)
    if (rec.file == canonical && rec.state != LoadState::Loaded) return;

  auto fail = [&](LoadState state, const std::string& message) {
    PluginRecord rec;
    rec.file = canonical;
    rec.state = state;
    rec.message = message;
    rec.name = canonical.stem().string();
    records_.push_back(std::move(rec));
  };

  if (const std::string why = untrustedBecause(canonical); !why.empty())
    return fail(LoadState::Untrusted, "not loaded: " + why);

  auto lib = std::make_shared<Library>();
  lib->file = canonical;
  try {
    // RTLD_NODELETE: code stays mapped after the last handle closes, so destructors of objects
    // that escaped their owner, and the sanitizers' stack traces, never point into unmapped code.
    const auto mode = static_cast<boost::dll::load_mode::type>(
        static_cast<int>(boost::dll::load_mode::rtld_now | boost::dll::load_mode::rtld_local) | RTLD_NODELETE);
    lib->library.load(boost::dll::fs::path(canonical.string()), mode);
  } catch (const std::exception& e) {
    return fail(LoadState::NotLoadable, std::string("cannot load the library: ") + e.what());
  }
  if (!lib->library.has("vantage_plugin_abi") || !lib->library.has("vantage_plugin_manifest"))
    return fail(LoadState::NotAPlugin,
                "the library does not export vantage_plugin_abi and vantage_plugin_manifest (not built with VANTAGE_PLUGIN_LIBRARY)");
  const int abi = lib->library.get<const int>("vantage_plugin_abi");
  if (abi != kAbiVersion)
    return fail(LoadState::AbiMismatch, "built against plugin ABI " + std::to_string(abi) + ", this host needs ABI " +
                                            std::to_string(kAbiVersion) + "; rebuild the plugin");
  if (!lib->library.has("vantage_plugin_build"))
    return fail(LoadState::AbiMismatch,
                "the library exports no vantage_plugin_build record (built without vantage/PluginLibrary.h); rebuild the plugin");
  if (const std::string why = abi::compare(abi::kBuild, lib->library.get<const abi::BuildRecord>("vantage_plugin_build"));
      !why.empty())
    return fail(LoadState::AbiMismatch, "built differently from this host: " + why + "; rebuild the plugin");
  try {
    lib->manifest = lib->library.get<const PluginManifest*()>("vantage_plugin_manifest")();
  } catch (const std::exception& e) {
    return fail(LoadState::ManifestError, std::string("the manifest function threw: ") + e.what());
  }
  if (!lib->manifest || lib->manifest->factories.empty())
    return fail(LoadState::ManifestError, "the manifest lists no factories");

  bool any = false;
  for (const auto& factory : lib->manifest->factories) {
    PluginRecord rec;
    rec.file = canonical;
    rec.kind = factory.kind;
    rec.name = factory.name;
    rec.version = factory.version;
    rec.description = factory.description;
    rec.interfaceId = factory.interfaceId;
    rec.parameters = factory.parameters;
    const std::string expected = interfaceIdForKind(factory.kind);
    if (expected.empty()) {
      rec.state = LoadState::InterfaceMismatch;
      rec.message = "unknown plugin kind '" + factory.kind + "'";
    } else if (factory.interfaceId != expected) {
      rec.state = LoadState::InterfaceMismatch;
      rec.message = "implements " + factory.interfaceId + ", this host provides " + expected;
    } else if (!factory.create) {
      rec.state = LoadState::ManifestError;
      rec.message = "the factory has no create function";
    } else {
      auto dup = std::find_if(entries_.begin(), entries_.end(), [&](const Entry& e) {
        return e.factory->kind == factory.kind && e.factory->name == factory.name;
      });
      if (dup != entries_.end()) {
        rec.state = LoadState::Duplicate;
        rec.message = "a " + factory.kind + " plugin named '" + factory.name + "' was already loaded from " +
                      dup->library->file.string();
      } else {
        rec.state = LoadState::Loaded;
        entries_.push_back({&factory, lib});
        any = true;
      }
    }
    records_.push_back(std::move(rec));
  }
  if (any) libraries_.push_back(lib);
}

std::vector<std::string> PluginHost::available(const std::string& kind) const {
  std::vector<std::string> names;
  for (const auto& e : entries_)
    if (e.factory->kind == kind) names.push_back(e.factory->name);
  std::sort(names.begin(), names.end());
  return names;
}

const PluginFactory& PluginHost::factory(const std::string& kind, const std::string& name) const {
  for (const auto& e : entries_)
    if (e.factory->kind == kind && e.factory->name == name) return *e.factory;
  std::string msg = "no " + kind + " plugin named '" + name + "' is loaded";
  for (const auto& rec : records_)
    if (rec.name == name && rec.state != LoadState::Loaded)
      msg += "; " + rec.file.string() + " did not load (" + toString(rec.state) + ": " + rec.message + ")";
  const auto names = available(kind);
  msg += names.empty() ? std::string("; none of this kind is loaded") : std::string("; available:");
  for (std::size_t i = 0; i < names.size(); ++i) msg += (i ? ", " : " ") + names[i];
  msg += " (searched:";
  for (const auto& p : searchPath_) msg += " " + p.string();
  msg += ")";
  throw PluginError(msg);
}

std::shared_ptr<Plugin> PluginHost::createObject(const std::string& kind, const std::string& name,
                                                 const std::string& interfaceId, const ParamValues& params) {
  const PluginFactory& f = factory(kind, name);
  if (f.interfaceId != interfaceId)
    throw PluginError("plugin '" + name + "' implements " + f.interfaceId + ", expected " + interfaceId);
  std::shared_ptr<Library> library;
  for (const auto& e : entries_)
    if (e.factory == &f) library = e.library;
  // Complete the parameters with defaults, and check them, so that a caller that builds
  // ParamValues by hand gets the same validation as a config file.
  ParamValues full = ParamValues::defaults(f.parameters);
  for (const auto& [key, value] : params.all()) {
    auto spec = std::find_if(f.parameters.begin(), f.parameters.end(), [&key = key](const ParamSpec& s) { return s.name == key; });
    if (spec == f.parameters.end()) throw PluginError("plugin '" + name + "' has no parameter '" + key + "'");
    if (auto problem = validate(*spec, value)) throw PluginError("plugin '" + name + "' parameter '" + key + "': " + *problem);
    full.set(key, value);
  }
  Plugin* raw = nullptr;
  try {
    raw = f.create(full);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw PluginError("plugin '" + name + "' (" + kind + ") failed to initialise: " + e.what());
  }
  if (!raw) throw PluginError("plugin '" + name + "' (" + kind + ") returned no object");
  raw->name_ = f.name;
  raw->version_ = f.version;
  raw->params_ = full;
  return std::static_pointer_cast<Plugin>(adoptObject(raw, library));
}

}  // namespace vantage
