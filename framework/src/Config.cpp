#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

#include <unordered_map>

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include "vantage/Config.h"
#include "vantage/PluginHost.h"

namespace fs = std::filesystem;

namespace vantage {

namespace {

// Aliases let a small file stand for a huge tree (one 100,000-point anchor aliased by 1,000
// features is 10^8 points in a 1 MB file). The tree's size as the job will walk it is counted
// here, in the time its distinct nodes take (an aliased node is the same node, met again), so
// such a config is refused before anything expands it.
constexpr double kMaxExpandedNodes = 5e6;

double expandedNodes(const YAML::Node& node, std::unordered_map<int, double>& memo, double cap) {
  if (!node.IsSequence() && !node.IsMap()) return 1;
  const int at = node.Mark().pos;
  if (at >= 0)
    if (auto it = memo.find(at); it != memo.end()) return it->second;
  double n = 1;
  for (const auto& item : node) {
    if (node.IsMap()) n += expandedNodes(item.first, memo, cap) + expandedNodes(item.second, memo, cap);
    else n += expandedNodes(item, memo, cap);
    if (n > cap) break;  // the answer is known: too big
  }
  if (at >= 0) memo[at] = n;
  return n;
}

// Where the text's second non-empty YAML document starts, if it has one. YAML::LoadAll is not
// used: yaml-cpp 0.7 (Debian 12) loops without end on a stray flow indicator (", E" or "," at
// the top level), appending an empty document each turn until memory runs out (yaml-cpp PR
// #1319, fixed after 0.7, found by fuzz_config). The documents are walked here as events, and the
// walk stops at the first document holding nothing but a null, as that fix does.
std::optional<YAML::Mark> secondDocument(const std::string& text) {
  struct Events final : YAML::EventHandler {
    YAML::Mark start;
    std::size_t events = 0;
    bool onlyNull = true;
    void OnDocumentStart(const YAML::Mark& mark) override {
      start = mark;
      events = 0;
      onlyNull = true;
    }
    void OnDocumentEnd() override {}
    void OnNull(const YAML::Mark&, YAML::anchor_t) override { ++events; }
    void OnAlias(const YAML::Mark&, YAML::anchor_t) override { more(); }
    void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override { more(); }
    void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override { more(); }
    void OnSequenceEnd() override {}
    void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override { more(); }
    void OnMapEnd() override {}
    void more() {
      ++events;
      onlyNull = false;
    }
  } events;
  std::istringstream in(text);
  YAML::Parser parser(in);
  int documents = 0;
  while (parser.HandleNextDocument(events)) {
    if (events.onlyNull && events.events <= 1) break;
    if (++documents == 2) return events.start;
  }
  return std::nullopt;
}

}  // namespace

ConfigNode::ConfigNode(YAML::Node node, std::shared_ptr<const ConfigSource> source, std::string key, YAML::Mark mark)
    : node_(std::move(node)), source_(std::move(source)), key_(std::move(key)), mark_(mark) {
  if (node_.IsDefined() && node_.Mark().line >= 0) mark_ = node_.Mark();
}

ConfigNode ConfigNode::loadString(const std::string& text, const fs::path& pretendFile) {
  auto source = std::make_shared<ConfigSource>();
  source->file = pretendFile;
  source->folder = pretendFile.has_parent_path() ? pretendFile.parent_path() : fs::path(".");
  try {
    // One document: a second one (after `---`) would be silently ignored by YAML::Load.
    if (const auto second = secondDocument(text))
      throw ConfigError(pretendFile.string(), second->line + 1, second->column + 1, "",
                        "a second YAML document (after '---'): a config is one document");
    YAML::Node root = YAML::Load(text);
    if (!root.IsMap())
      throw ConfigError(pretendFile.string(), root.Mark().line + 1, root.Mark().column + 1, "",
                        "expected a map of top-level keys (task, scene, ...)");
    std::unordered_map<int, double> memo;
    if (const double n = expandedNodes(root, memo, kMaxExpandedNodes); n > kMaxExpandedNodes) {
      std::ostringstream ss;
      ss << "the configuration, with its aliases (*name) expanded, has more than 5 million"
         << " values; an alias repeats its anchor's whole tree each time it is used: list large data once";
      throw ConfigError(pretendFile.string(), 1, 1, "", ss.str());
    }
    return ConfigNode(root, source, "", root.Mark());
  } catch (const YAML::DeepRecursion& e) {
    throw ConfigError(pretendFile.string(), e.mark.line + 1, e.mark.column + 1, "",
                      "lists or maps nested deeper than " + std::to_string(e.depth() - 1) +
                          " levels, more than YAML reading allows (a config needs a few)");
  } catch (const YAML::ParserException& e) {
    throw ConfigError(pretendFile.string(), e.mark.line + 1, e.mark.column + 1, "", "YAML syntax error: " + e.msg);
  }
}

double ConfigNode::expandedValues(double cap) const {
  std::unordered_map<int, double> memo;
  return node_.IsDefined() ? expandedNodes(node_, memo, cap) : 0.0;
}

ConfigNode ConfigNode::loadFile(const fs::path& file) {
  // Only regular files of a bounded size: a FIFO or a device would block the read or feed it
  // without end (`validate /dev/zero`).
  constexpr std::uintmax_t kMaxBytes = 16u << 20;
  std::error_code ec;
  const fs::file_status status = fs::status(file, ec);
  if (fs::exists(status) && !fs::is_regular_file(status))
    throw ConfigError(file.string(), 0, 0, "",
                      fs::is_directory(status) ? "is a folder, expected a YAML configuration file"
                                               : "is not a regular file (a FIFO, a device or a socket), expected a YAML configuration file");
  if (fs::exists(status) && fs::file_size(file, ec) > kMaxBytes)
    throw ConfigError(file.string(), 0, 0, "",
                      "is " + std::to_string(fs::file_size(file, ec) >> 20) + " MiB; a configuration file may be at most 16 MiB");
  std::ifstream in(file);
  if (!in) throw ConfigError(file.string(), 0, 0, "", "cannot open the configuration file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  fs::path absolute = fs::absolute(file).lexically_normal();
  ConfigNode root = loadString(buffer.str(), file);
  auto source = std::make_shared<ConfigSource>();
  source->file = file;
  source->folder = absolute.parent_path();
  root.source_ = source;
  return root;
}

namespace {
std::string childKey(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}
}  // namespace

ConfigNode ConfigNode::operator[](const std::string& key) const {
  if (!node_.IsMap()) return ConfigNode(YAML::Node(YAML::NodeType::Undefined), source_, childKey(key_, key), mark_);
  return ConfigNode(node_[key], source_, childKey(key_, key), mark_);
}

ConfigNode ConfigNode::at(std::size_t index) const {
  return ConfigNode(node_[index], source_, key_ + "[" + std::to_string(index) + "]", mark_);
}

ConfigNode ConfigNode::require(const std::string& key) const {
  expectMap();
  ConfigNode child = (*this)[key];
  if (!child.node_.IsDefined()) fail("missing required key '" + key + "'");
  if (child.node_.IsNull()) child.fail("a value is required");
  return child;
}

std::vector<std::string> ConfigNode::keys() const {
  std::vector<std::string> out;
  if (!node_.IsMap()) return out;
  for (const auto& kv : node_) out.push_back(kv.first.Scalar());
  return out;
}

void ConfigNode::expectMap() const {
  if (!node_.IsMap()) fail("expected a map (key: value entries)");
}

void ConfigNode::expectSequence() const {
  if (!node_.IsSequence()) fail("expected a list");
}

void ConfigNode::allowOnly(const std::vector<std::string>& allowed) const {
  expectMap();
  std::set<std::string> seen;
  for (const auto& kv : node_) {
    const std::string k = kv.first.Scalar();
    const YAML::Mark m = kv.first.Mark();
    if (!seen.insert(k).second)
      throw ConfigError(source_->file.string(), m.line + 1, m.column + 1, childKey(key_, k), "duplicate key");
    if (std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
      std::string msg = "unknown key";
      const std::string guess = closestMatch(k, allowed);
      if (!guess.empty()) msg += "; did you mean '" + guess + "'?";
      msg += " Expected one of:";
      for (std::size_t i = 0; i < allowed.size(); ++i) msg += (i ? ", " : " ") + allowed[i];
      throw ConfigError(source_->file.string(), m.line + 1, m.column + 1, childKey(key_, k), msg);
    }
  }
}

void ConfigNode::fail(const std::string& what) const {
  throw ConfigError(source_->file.string(), line(), column(), key_, what);
}

// A quoted scalar ("32", '1.5') is a string in YAML, whatever it spells: numbers and booleans
// are written plain (yaml-cpp tags quoted scalars "!").
void ConfigNode::failIfQuoted(const char* expected) const {
  if (node_.Tag() == "!") fail(std::string("expected ") + expected + ", got the quoted string \"" + node_.Scalar() + "\" (write it without quotes)");
}

double ConfigNode::asDouble(bool allowInfinity) const {
  if (!node_.IsScalar()) fail("expected a number");
  failIfQuoted("a number");
  double v;
  try {
    v = node_.as<double>();
  } catch (const YAML::Exception&) {
    fail("expected a number, got '" + node_.Scalar() + "'");
  }
  if (std::isnan(v)) fail("NaN is not a valid value; expected a number");
  if (std::isinf(v) && !allowInfinity) fail("infinity is not allowed here; expected a finite number");
  return v;
}

double ConfigNode::asDouble(double min, double max, bool allowInfinity) const {
  const double v = asDouble(allowInfinity);
  if (v < min || (v > max && !(allowInfinity && std::isinf(v)))) {
    std::ostringstream os;
    os << v << " is out of range; expected a number in [" << min << ", " << max << "]";
    fail(os.str());
  }
  return v;
}

std::int64_t ConfigNode::asInt(std::int64_t min, std::int64_t max) const {
  if (!node_.IsScalar()) fail("expected an integer");
  failIfQuoted("an integer");
  std::int64_t v;
  try {
    v = node_.as<std::int64_t>();
  } catch (const YAML::Exception&) {
    fail("expected an integer, got '" + node_.Scalar() + "'");
  }
  if (v < min || v > max)
    fail(std::to_string(v) + " is out of range; expected an integer in [" + std::to_string(min) + ", " +
         std::to_string(max) + "]");
  return v;
}

bool ConfigNode::asBool() const {
  if (!node_.IsScalar()) fail("expected true or false");
  failIfQuoted("true or false");
  try {
    return node_.as<bool>();
  } catch (const YAML::Exception&) {
    fail("expected true or false, got '" + node_.Scalar() + "'");
  }
}

std::string ConfigNode::asString() const {
  if (!node_.IsScalar()) fail("expected a text value");
  return node_.Scalar();
}

std::string ConfigNode::asChoice(const std::vector<std::string>& choices) const {
  const std::string v = asString();
  if (std::find(choices.begin(), choices.end(), v) != choices.end()) return v;
  std::string msg = "'" + v + "' is not valid";
  const std::string guess = closestMatch(v, choices);
  if (!guess.empty()) msg += "; did you mean '" + guess + "'?";
  msg += " Expected one of:";
  for (std::size_t i = 0; i < choices.size(); ++i) msg += (i ? ", " : " ") + choices[i];
  fail(msg);
}

Vec3 ConfigNode::asVec3() const {
  if (!node_.IsSequence() || node_.size() != 3) fail("expected a list of three numbers [x, y, z]");
  return Vec3(at(0).asDouble(), at(1).asDouble(), at(2).asDouble());
}

std::vector<Vec3> ConfigNode::asVec3List() const {
  expectSequence();
  std::vector<Vec3> out;
  for (std::size_t i = 0; i < node_.size(); ++i) out.push_back(at(i).asVec3());
  return out;
}

std::vector<double> ConfigNode::asDoubleList() const {
  expectSequence();
  std::vector<double> out;
  for (std::size_t i = 0; i < node_.size(); ++i) out.push_back(at(i).asDouble(true));
  return out;
}

fs::path ConfigNode::asPath(bool mustExist) const {
  const std::string text = asString();
  if (text.empty()) fail("expected a file path");
  fs::path p(text);
  if (p.is_relative()) p = source_->folder / p;
  p = p.lexically_normal();
  if (mustExist && !fs::exists(p)) fail("file not found: " + p.string() + " (relative paths are resolved against the config file's folder)");
  return p;
}

ParamValues parseParameters(const ConfigNode& params, const std::vector<ParamSpec>& specs, const std::string& pluginName) {
  ParamValues values = ParamValues::defaults(specs);
  if (!params.defined()) return values;
  params.expectMap();
  std::vector<std::string> names;
  for (const auto& s : specs) names.push_back(s.name);
  if (names.empty() && params.size() > 0) params.fail("plugin '" + pluginName + "' takes no parameters");
  params.allowOnly(names);
  for (const auto& spec : specs) {
    ConfigNode node = params[spec.name];
    if (!node.defined()) continue;
    ParamValue value;
    switch (spec.type) {
      case ParamType::Bool: value = node.asBool(); break;
      case ParamType::Int:
        value = node.asInt(std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max());
        break;
      case ParamType::Double: value = node.asDouble(spec.allowInfinity); break;
      case ParamType::String: value = node.asString(); break;
      case ParamType::Choice: value = node.asChoice(spec.choices); break;
      case ParamType::DoubleList: value = node.asDoubleList(); break;
    }
    if (auto problem = validate(spec, value)) node.fail(*problem + " (" + spec.description + ")");
    values.set(spec.name, value);
  }
  return values;
}

PluginChoice parsePluginChoice(const ConfigNode& section, const std::string& kind, const PluginHost& host,
                               const std::string& defaultName) {
  PluginChoice choice;
  choice.kind = kind;
  if (!section.defined()) {
    if (defaultName.empty()) section.fail("missing required section (a map with 'plugin' and optional 'params')");
    choice.name = defaultName;
    choice.params = ParamValues::defaults(host.factory(kind, defaultName).parameters);
    return choice;
  }
  section.allowOnly({"plugin", "params"});
  ConfigNode nameNode = section.require("plugin");
  choice.name = nameNode.asString();
  const std::vector<std::string> names = host.available(kind);
  if (std::find(names.begin(), names.end(), choice.name) == names.end()) {
    std::string msg = "unknown " + kind + " plugin '" + choice.name + "'";
    const std::string guess = closestMatch(choice.name, names);
    if (!guess.empty()) msg += "; did you mean '" + guess + "'?";
    msg += names.empty() ? std::string(" No plugin of this kind is loaded (see 'vantage plugins').")
                         : std::string(" Available:");
    for (std::size_t i = 0; i < names.size(); ++i) msg += (i ? ", " : " ") + names[i];
    nameNode.fail(msg);
  }
  choice.params = parseParameters(section["params"], host.factory(kind, choice.name).parameters, choice.name);
  return choice;
}

std::string closestMatch(std::string_view word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t bestDistance = std::numeric_limits<std::size_t>::max();
  for (const auto& c : candidates) {
    std::vector<std::size_t> prev(c.size() + 1), cur(c.size() + 1);
    for (std::size_t j = 0; j <= c.size(); ++j) prev[j] = j;
    for (std::size_t i = 1; i <= word.size(); ++i) {
      cur[0] = i;
      for (std::size_t j = 1; j <= c.size(); ++j)
        cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (word[i - 1] == c[j - 1] ? 0 : 1)});
      std::swap(prev, cur);
    }
    if (prev[c.size()] < bestDistance) {
      bestDistance = prev[c.size()];
      best = c;
    }
  }
  const std::size_t limit = std::max<std::size_t>(1, std::min(word.size(), best.size()) / 3);
  return bestDistance <= limit ? best : std::string();
}

}  // namespace vantage
