#pragma once
// Finds plugin libraries, loads them, says why one did not load, and creates plugin objects
// that keep their library loaded.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "vantage/Error.h"
#include "vantage/Plugin.h"

namespace vantage {

enum class LoadState {
  Loaded,
  NotLoadable,        ///< dlopen failed (not a shared library, missing dependency, ...)
  NotAPlugin,         ///< no vantage_plugin_abi / vantage_plugin_manifest symbol
  AbiMismatch,        ///< built against another kAbiVersion, or with another compiler ABI, Eigen alignment or type layout
  InterfaceMismatch,  ///< a factory implements another version of its interface
  ManifestError,      ///< the manifest function threw or is malformed
  Duplicate,          ///< a plugin of that kind and name was already loaded from another file
  Untrusted           ///< the file or its folder can be changed by other users: not loaded
};
const char* toString(LoadState state);

struct PluginRecord {
  std::filesystem::path file;
  LoadState state = LoadState::NotLoadable;
  std::string message;  ///< why it did not load, empty when loaded
  std::string kind;     ///< for factory records
  std::string name;
  std::string version;
  std::string description;
  std::string interfaceId;
  std::vector<ParamSpec> parameters;
};

class PluginHost {
 public:
  PluginHost();
  ~PluginHost();
  PluginHost(const PluginHost&) = delete;
  PluginHost& operator=(const PluginHost&) = delete;

  /// The trusted folders (docs/plugins.md, "Trust"): the folder next to the running program
  /// (../lib/vantage/plugins), then VANTAGE_PLUGIN_PATH, then the user's list (userTrustFile()).
  static std::vector<std::filesystem::path> defaultSearchPath();
  /// $XDG_CONFIG_HOME/vantage/plugin-path, else ~/.config/vantage/plugin-path: one folder a line,
  /// '#' starts a comment; empty when neither variable is set.
  static std::filesystem::path userTrustFile();
  /// Adds a folder to search, and so trusts it: the caller vouches for the code in it.
  void addSearchPath(const std::filesystem::path& folder);
  const std::vector<std::filesystem::path>& searchPath() const noexcept { return searchPath_; }
  /// Whether a folder is in the search path (compared as canonical paths).
  bool trusts(const std::filesystem::path& folder) const;
  /// Why a plugin file (or the folder holding it) may not be loaded: writable by other users, a
  /// folder others may write to without the sticky bit, or owned by a user other than this one
  /// and root. Empty when it may.
  static std::string untrustedBecause(const std::filesystem::path& file);

  /// Loads every vantage_plugin_*.so in the search path not loaded yet. Never throws for a bad
  /// library: its record says why. A file that untrustedBecause() refuses is not opened.
  void discover();
  /// Loads one library file (tests, explicit paths).
  void loadFile(const std::filesystem::path& file);

  /// One record per loaded factory and one per library that failed, in discovery order.
  const std::vector<PluginRecord>& records() const noexcept { return records_; }
  /// Names of loaded plugins of a kind, sorted.
  std::vector<std::string> available(const std::string& kind) const;
  /// The factory, or PluginError naming the kind, the name and every available one.
  const PluginFactory& factory(const std::string& kind, const std::string& name) const;

  /// Creates a plugin object; the interface's kInterfaceId must match the factory's.
  template <class Interface>
  std::shared_ptr<Interface> create(const std::string& kind, const std::string& name, const ParamValues& params) {
    auto object = createObject(kind, name, Interface::kInterfaceId, params);
    auto typed = std::dynamic_pointer_cast<Interface>(object);
    if (!typed) throw PluginError("plugin '" + name + "' (" + kind + ") does not implement " + Interface::kInterfaceId);
    return typed;
  }

 private:
  std::shared_ptr<Plugin> createObject(const std::string& kind, const std::string& name, const std::string& interfaceId,
                                       const ParamValues& params);
  struct Library;
  std::vector<std::filesystem::path> searchPath_;
  std::vector<PluginRecord> records_;
  std::vector<std::shared_ptr<Library>> libraries_;
  struct Entry {
    const PluginFactory* factory;
    std::shared_ptr<Library> library;
  };
  std::vector<Entry> entries_;
};

/// The interface id the host expects for a plugin kind ("accessibility" -> ...).
std::string interfaceIdForKind(const std::string& kind);

}  // namespace vantage
