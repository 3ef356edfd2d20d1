#include "underride/common/case_values.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#ifndef UNDERRIDE_SOURCE_DATA_DIR
#define UNDERRIDE_SOURCE_DATA_DIR ""
#endif

namespace underride {

std::size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

const KeyDef* Schema::Find(std::string_view key) const {
  for (const auto& k : keys_)
    if (k.key == key) return &k;
  return nullptr;
}

std::string Schema::Nearest(std::string_view key) const {
  std::string best;
  std::size_t best_d = static_cast<std::size_t>(-1), best_raw = best_d;
  // Prefer a key with the same leaf name in another section (counted as one edit), then the
  // smallest edit distance; ties go to the smaller true edit distance, so that a typo in the
  // section ("springs.radiatr.clearance_mm") finds its own section, not the first one with
  // the same leaf.
  const auto leaf = [](std::string_view k) {
    const auto p = k.rfind('.');
    return p == std::string_view::npos ? k : k.substr(p + 1);
  };
  for (const auto& k : keys_) {
    const std::size_t raw = EditDistance(key, k.key);
    const std::size_t d = leaf(key) == leaf(k.key) ? std::min<std::size_t>(raw, 1) : raw;
    if (d < best_d || (d == best_d && raw < best_raw)) {
      best_d = d;
      best_raw = raw;
      best = k.key;
    }
  }
  return best;
}

namespace {

bool TypeFits(KeyType t, const toml::Value& v) {
  switch (t) {
    case KeyType::kNumber: return v.is_number();
    case KeyType::kString: return v.is_string();
    case KeyType::kBool: return v.is_bool();
    case KeyType::kArray: return v.is_array();
  }
  return false;
}

const char* TypeWord(KeyType t) {
  switch (t) {
    case KeyType::kNumber: return "a number";
    case KeyType::kString: return "a string";
    case KeyType::kBool: return "true or false";
    case KeyType::kArray: return "an array";
  }
  return "";
}

}  // namespace

void CaseValues::Set(const std::string& key, const toml::Value& value) {
  const KeyDef* def = schema_->Find(key);
  if (def == nullptr) {
    InputError::Detail d;
    d.where = value.where;
    d.key = key;
    d.problem = "unknown key";
    const std::string near = schema_->Nearest(key);
    d.hint = near.empty() ? "see docs/case-files.md" : "did you mean '" + near + "'? (see docs/case-files.md)";
    throw InputError(d);
  }
  if (!TypeFits(def->type, value)) {
    InputError::Detail d;
    d.where = value.where;
    d.key = key;
    d.problem = "wrong type";
    d.given = value.TypeName() + " " + value.ToToml();
    d.expected = TypeWord(def->type) + (def->unit.empty() ? std::string() : " in " + def->unit);
    throw InputError(d);
  }
  if (def->type == KeyType::kString && !def->choices.empty()) {
    const auto& s = std::get<std::string>(value.data);
    if (std::find(def->choices.begin(), def->choices.end(), s) == def->choices.end()) {
      InputError::Detail d;
      d.where = value.where;
      d.key = key;
      d.problem = "not one of the known choices";
      d.given = "\"" + s + "\"";
      std::string list;
      for (const auto& c : def->choices) list += (list.empty() ? "" : ", ") + c;
      d.expected = "one of " + list;
      throw InputError(d);
    }
  }
  if (def->type == KeyType::kNumber && !std::isfinite(value.as_number())) {
    InputError::Detail d;
    d.where = value.where;
    d.key = key;
    d.problem = "must be finite";
    d.given = value.ToToml();
    throw InputError(d);
  }
  for (const auto& group : schema_->exclusive()) {
    if (std::find(group.begin(), group.end(), key) == group.end()) continue;
    for (const auto& partner : group) {
      if (partner == key) continue;
      const auto it = values_.find(partner);
      if (it != values_.end() && it->second.where.origin != value.where.origin) values_.erase(it);
    }
  }
  values_[key] = value;
}

void CaseValues::SetNumber(const std::string& key, double v, const std::string& origin) {
  toml::Value val;
  val.data = v;
  val.where = {origin, 0};
  Set(key, val);
}

void CaseValues::Apply(const toml::Value& document) {
  for (const auto& leaf : toml::Flatten(document)) Set(leaf.key, leaf.value);
}

void CaseValues::ApplyAssignment(std::string_view assignment, const std::string& origin) {
  const auto eq = assignment.find('=');
  if (eq == std::string_view::npos || eq == 0) {
    InputError::Detail d;
    d.where = {origin, 0};
    d.problem = "malformed assignment";
    d.given = "'" + std::string(assignment) + "'";
    d.expected = "section.key=value, e.g. damper.damping_ratio=0.3";
    throw InputError(d);
  }
  std::string key(assignment.substr(0, eq));
  while (!key.empty() && key.back() == ' ') key.pop_back();
  const toml::Value v = toml::ParseValue(assignment.substr(eq + 1), {origin + " " + key, 0});
  Set(key, v);
}

const toml::Value* CaseValues::Raw(std::string_view key) const {
  const auto it = values_.find(std::string(key));
  if (it != values_.end()) return &it->second;
  const KeyDef* def = schema_->Find(key);
  if (def != nullptr && def->fallback) return &*def->fallback;
  return nullptr;
}

const toml::Value& CaseValues::Lookup(std::string_view key) const {
  const KeyDef* def = schema_->Find(key);
  UNDERRIDE_CHECK(def != nullptr, "key '" + std::string(key) + "' missing from the schema");
  const toml::Value* v = Raw(key);
  if (v == nullptr) {
    InputError::Detail d;
    d.key = std::string(key);
    d.problem = "required key is missing";
    d.expected = TypeWord(def->type) + (def->unit.empty() ? std::string() : " in " + def->unit);
    d.hint = def->doc;
    throw InputError(d);
  }
  return *v;
}

double CaseValues::Number(std::string_view key) const { return Lookup(key).as_number(); }
std::string CaseValues::String(std::string_view key) const {
  return std::get<std::string>(Lookup(key).data);
}
bool CaseValues::Bool(std::string_view key) const { return std::get<bool>(Lookup(key).data); }
std::vector<double> CaseValues::NumberArray(std::string_view key) const {
  const toml::Value& v = Lookup(key);
  std::vector<double> out;
  for (const auto& e : v.array()) {
    if (!e.is_number()) throw Error(key, "array holds a " + e.TypeName(), "an array of numbers");
    out.push_back(e.as_number());
  }
  return out;
}

SourceLocation CaseValues::Where(std::string_view key) const {
  const auto it = values_.find(std::string(key));
  if (it != values_.end()) return it->second.where;
  return {"default", 0};
}

InputError CaseValues::Error(std::string_view key, const std::string& problem,
                             const std::string& expected, const std::string& hint) const {
  InputError::Detail d;
  d.where = Where(key);
  d.key = std::string(key);
  d.problem = problem;
  if (const toml::Value* v = Raw(key)) d.given = v->ToToml();
  d.expected = expected;
  d.hint = hint;
  return InputError(d);
}

std::string CaseValues::ToToml() const {
  std::ostringstream os;
  std::string section = "\x01";
  std::vector<const KeyDef*> keys;
  for (const auto& k : schema_->keys()) keys.push_back(&k);
  std::stable_sort(keys.begin(), keys.end(), [](const KeyDef* a, const KeyDef* b) {
    return a->key.substr(0, a->key.rfind('.')) < b->key.substr(0, b->key.rfind('.'));
  });
  for (const KeyDef* k : keys) {
    const toml::Value* v = Raw(k->key);
    if (v == nullptr) continue;
    const auto dot = k->key.rfind('.');
    const std::string sec = dot == std::string::npos ? "" : k->key.substr(0, dot);
    if (sec != section) {
      if (section != "\x01") os << "\n";
      if (!sec.empty()) os << "[" << sec << "]\n";
      section = sec;
    }
    // A default whose exclusive partner was given is shown as a comment, so the file reloads.
    bool superseded = false;
    if (values_.count(k->key) == 0)
      for (const auto& group : schema_->exclusive())
        if (std::find(group.begin(), group.end(), k->key) != group.end())
          for (const auto& partner : group)
            if (partner != k->key && values_.count(partner) > 0) superseded = true;
    if (superseded) os << "# ";
    os << k->key.substr(dot == std::string::npos ? 0 : dot + 1) << " = " << v->ToToml();
    std::string comment = k->doc;
    if (!k->unit.empty()) comment += " [" + k->unit + "]";
    if (values_.count(k->key) == 0) comment += " (default)";
    os << "  # " << comment << "\n";
  }
  return os.str();
}

namespace {
std::string& DataDirOverride() {
  static std::string dir;
  return dir;
}
}  // namespace

void SetDataDir(const std::string& dir) { DataDirOverride() = dir; }

std::string DataDir() {
  if (!DataDirOverride().empty()) return DataDirOverride();
  if (const char* env = std::getenv("UNDERRIDE_DATA_DIR"); env != nullptr && *env != '\0') return env;
  return UNDERRIDE_SOURCE_DATA_DIR;
}

std::vector<std::string> PresetNames() {
  std::vector<std::string> names;
  const std::filesystem::path dir = std::filesystem::path(DataDir()) / "presets";
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.path().extension() == ".toml") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string PresetPath(const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(DataDir()) / "presets" / (name + ".toml");
  if (std::filesystem::exists(p)) return p.string();
  InputError::Detail d;
  d.key = "--preset";
  d.problem = "unknown preset";
  d.given = "'" + name + "'";
  std::string list;
  for (const auto& n : PresetNames()) list += (list.empty() ? "" : ", ") + n;
  d.expected = list.empty() ? "a preset under " + DataDir() + "/presets" : "one of " + list;
  d.hint = "set UNDERRIDE_DATA_DIR if the data directory moved";
  throw InputError(d);
}

}  // namespace underride
