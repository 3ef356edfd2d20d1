#pragma once
/// @file case_values.hpp
/// Case files: a Schema lists every accepted key (type, unit, default, documentation); CaseValues
/// holds the values a user gave (file, preset, `--set` override, Python dict), each with where it
/// came from, and answers typed look-ups with the schema's defaults. Unknown or misspelt keys are
/// rejected with the location and the nearest valid key. Models build their plain parameter
/// structs from CaseValues (see impact/impact_case.hpp), so a design variable or a fitted
/// parameter is "a key and a number", never new code.
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "underride/common/toml.hpp"

namespace underride {

enum class KeyType { kNumber, kString, kBool, kArray };

/// A schema default: the value with the location "default", so that messages say where a value
/// came from. Used by every module's schema.
[[nodiscard]] inline toml::Value DefaultValue(toml::Value v) {
  v.where = {"default", 0};
  return v;
}
[[nodiscard]] inline toml::Value DefaultNumber(double v) { return DefaultValue(toml::Value{v, {}}); }
[[nodiscard]] inline toml::Value DefaultString(const std::string& v) { return DefaultValue(toml::Value{v, {}}); }
[[nodiscard]] inline toml::Value DefaultBool(bool v) { return DefaultValue(toml::Value{v, {}}); }

struct KeyDef {
  std::string key;                   ///< dotted key, "damper.damping_ratio"
  KeyType type{KeyType::kNumber};
  std::string unit;                  ///< SI unit (or the unit the key name says), "" if none
  std::string doc;                   ///< one line, with the thesis symbol
  std::optional<toml::Value> fallback{};  ///< default; empty = required or "see doc"
  std::vector<std::string> choices{};     ///< allowed strings for kString keys
};

class Schema {
 public:
  Schema() = default;
  explicit Schema(std::vector<KeyDef> keys) : keys_(std::move(keys)) {}
  void Add(KeyDef k) { keys_.push_back(std::move(k)); }
  void Merge(const Schema& other) {
    for (const auto& k : other.keys_) keys_.push_back(k);
    for (const auto& g : other.exclusive_) exclusive_.push_back(g);
  }
  /// Keys that say the same thing in different ways (impact.speed / impact.speed_kmh). A value
  /// from a later source (an override) replaces its partners from earlier sources; two of them in
  /// one source is an error for the model's builder to report.
  void AddExclusive(std::vector<std::string> keys) { exclusive_.push_back(std::move(keys)); }
  [[nodiscard]] const std::vector<std::vector<std::string>>& exclusive() const { return exclusive_; }
  [[nodiscard]] const KeyDef* Find(std::string_view key) const;
  /// The closest valid key by edit distance (for "did you mean").
  [[nodiscard]] std::string Nearest(std::string_view key) const;
  [[nodiscard]] const std::vector<KeyDef>& keys() const { return keys_; }

 private:
  std::vector<KeyDef> keys_;
  std::vector<std::vector<std::string>> exclusive_;
};

/// Number of single-character edits between two strings (Levenshtein).
std::size_t EditDistance(std::string_view a, std::string_view b);

class CaseValues {
 public:
  explicit CaseValues(const Schema* schema) : schema_(schema) {}

  /// Sets one key, checking that the schema knows it and that the type fits.
  void Set(const std::string& key, const toml::Value& value);
  /// Convenience for programmatic overrides (design variables, sweeps).
  void SetNumber(const std::string& key, double v, const std::string& origin = "<program>");
  /// Applies every leaf of a parsed TOML document.
  void Apply(const toml::Value& document);
  /// Applies "section.key=value" (as given to --set); `origin` names the source in errors.
  void ApplyAssignment(std::string_view assignment, const std::string& origin = "--set");

  [[nodiscard]] bool Has(std::string_view key) const { return values_.count(std::string(key)) > 0; }
  [[nodiscard]] double Number(std::string_view key) const;
  [[nodiscard]] std::string String(std::string_view key) const;
  [[nodiscard]] bool Bool(std::string_view key) const;
  [[nodiscard]] std::vector<double> NumberArray(std::string_view key) const;
  [[nodiscard]] const toml::Value* Raw(std::string_view key) const;
  [[nodiscard]] SourceLocation Where(std::string_view key) const;

  /// An InputError that names the key and where its value came from.
  [[nodiscard]] InputError Error(std::string_view key, const std::string& problem,
                                 const std::string& expected, const std::string& hint = "") const;

  /// The whole resolved case (given values and defaults) as a TOML document, grouped by section.
  [[nodiscard]] std::string ToToml() const;
  [[nodiscard]] const Schema& schema() const { return *schema_; }
  [[nodiscard]] const std::map<std::string, toml::Value>& given() const { return values_; }

 private:
  const toml::Value& Lookup(std::string_view key) const;
  const Schema* schema_;
  std::map<std::string, toml::Value> values_;
};

/// Directory that holds the shipped data (presets, curves, references). Order: an explicit
/// SetDataDir() (the Python package does this), $UNDERRIDE_DATA_DIR, the source tree's data/.
std::string DataDir();
void SetDataDir(const std::string& dir);
/// Path of a shipped preset; an unknown name throws an InputError listing the known presets.
std::string PresetPath(const std::string& name);
/// Names of all shipped presets (data/presets/*.toml), sorted.
std::vector<std::string> PresetNames();

}  // namespace underride
