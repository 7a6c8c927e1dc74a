#pragma once
// Strict YAML reading: every value is read through a ConfigNode that knows its file, line and
// dotted key, so every error says where it is and what was expected.
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "vantage/Error.h"
#include "vantage/Parameters.h"
#include "vantage/Types.h"

namespace vantage {

class PluginHost;

struct ConfigSource {
  std::filesystem::path file;  ///< as given (absolute where possible)
  std::filesystem::path folder;
};

class ConfigNode {
 public:
  ConfigNode(YAML::Node node, std::shared_ptr<const ConfigSource> source, std::string key, YAML::Mark mark);

  /// Parses a file; YAML syntax errors become ConfigErrors with the parser's line.
  static ConfigNode loadFile(const std::filesystem::path& file);
  static ConfigNode loadString(const std::string& text, const std::filesystem::path& pretendFile);

  bool defined() const { return node_.IsDefined() && !node_.IsNull(); }
  bool isMap() const { return node_.IsMap(); }
  /// How many values (scalars, lists and maps) this node's tree has with its aliases expanded,
  /// counted in the time of its distinct nodes; stops counting past `cap`.
  double expandedValues(double cap = 1e300) const;
  bool isSequence() const { return node_.IsSequence(); }
  bool isScalar() const { return node_.IsScalar(); }
  std::size_t size() const { return node_.size(); }

  ConfigNode operator[](const std::string& key) const;  ///< child, possibly undefined
  ConfigNode at(std::size_t index) const;
  ConfigNode require(const std::string& key) const;      ///< child, or "missing key" error
  std::vector<std::string> keys() const;
  /// Errors on the first key not in `allowed`, suggesting the closest allowed one.
  void allowOnly(const std::vector<std::string>& allowed) const;
  void expectMap() const;
  void expectSequence() const;

  double asDouble(bool allowInfinity = false) const;
  double asDouble(double min, double max, bool allowInfinity = false) const;
  std::int64_t asInt(std::int64_t min, std::int64_t max) const;
  bool asBool() const;
  std::string asString() const;
  std::string asChoice(const std::vector<std::string>& choices) const;
  Vec3 asVec3() const;
  std::vector<Vec3> asVec3List() const;
  std::vector<double> asDoubleList() const;
  /// A path resolved against the config file's folder; must exist when mustExist.
  std::filesystem::path asPath(bool mustExist) const;

  [[noreturn]] void fail(const std::string& what) const;
  /// Fails when the scalar was quoted (a string in YAML) where a number or boolean is expected.
  void failIfQuoted(const char* expected) const;

  const std::string& key() const noexcept { return key_; }
  int line() const noexcept { return mark_.line >= 0 ? mark_.line + 1 : 0; }
  int column() const noexcept { return mark_.column >= 0 ? mark_.column + 1 : 0; }
  const ConfigSource& source() const { return *source_; }
  const YAML::Node& yaml() const noexcept { return node_; }

 private:
  YAML::Node node_;
  std::shared_ptr<const ConfigSource> source_;
  std::string key_;
  YAML::Mark mark_;
};

/// Reads a `params` map against the declared specs; fills defaults; rejects unknown keys.
ParamValues parseParameters(const ConfigNode& params, const std::vector<ParamSpec>& specs,
                            const std::string& pluginName);

/// A `{plugin: NAME, params: {...}}` section.
struct PluginChoice {
  std::string kind;
  std::string name;
  ParamValues params;
};
PluginChoice parsePluginChoice(const ConfigNode& section, const std::string& kind, const PluginHost& host,
                               const std::string& defaultName = {});

/// The closest candidate by edit distance when it is close enough to be a typo, else empty.
std::string closestMatch(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace vantage
