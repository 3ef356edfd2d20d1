#include "cli.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "underride/common/json.hpp"
#include "underride/criteria/pulse_report.hpp"

#ifndef UNDERRIDE_PYTHON_EXECUTABLE
#define UNDERRIDE_PYTHON_EXECUTABLE "python3"
#endif
#ifndef UNDERRIDE_PYTHON_SOURCE_DIR
#define UNDERRIDE_PYTHON_SOURCE_DIR ""
#endif

namespace underride::app {
namespace {
[[noreturn]] void Usage(const std::string& cmd, const std::string& problem, const std::string& given,
                        const std::string& hint) {
  InputError::Detail d;
  d.where = {"underride " + cmd, 0};
  d.problem = problem;
  d.given = given;
  d.hint = hint.empty() ? "run 'underride " + cmd + " --help'" : hint;
  throw UsageError(d);
}
}  // namespace

bool Args::Flag(const std::string& name) {
  bool found = false;
  for (std::size_t i = 0; i < argv_.size(); ++i) {
    if (argv_[i] == name) {
      used_[i] = true;
      found = true;
    } else if (argv_[i].rfind(name + "=", 0) == 0) {
      Usage(command_, "option " + name + " takes no value", "'" + argv_[i] + "'", "");
    }
  }
  return found;
}

std::optional<std::string> Args::Option(const std::string& name) {
  std::optional<std::string> out;
  for (std::size_t i = 0; i < argv_.size(); ++i) {
    if (used_[i]) continue;
    if (argv_[i] == name) {
      if (i + 1 >= argv_.size() || (argv_[i + 1].rfind("--", 0) == 0 && argv_[i + 1].size() > 2))
        Usage(command_, "option " + name + " needs a value", "", "");
      used_[i] = used_[i + 1] = true;
      out = argv_[i + 1];
      ++i;
    } else if (argv_[i].rfind(name + "=", 0) == 0) {
      used_[i] = true;
      out = argv_[i].substr(name.size() + 1);
    }
  }
  return out;
}

std::optional<std::string> Args::OptionalValue(const std::string& name) {
  std::optional<std::string> out;
  for (std::size_t i = 0; i < argv_.size(); ++i) {
    if (argv_[i] == name) {
      used_[i] = true;
      out = "";
    } else if (argv_[i].rfind(name + "=", 0) == 0) {
      used_[i] = true;
      out = argv_[i].substr(name.size() + 1);
    }
  }
  return out;
}

std::vector<std::string> Args::Multi(const std::string& name) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < argv_.size(); ++i) {
    if (used_[i]) continue;
    if (argv_[i] == name) {
      if (i + 1 >= argv_.size()) Usage(command_, "option " + name + " needs a value", "", "");
      used_[i] = used_[i + 1] = true;
      out.push_back(argv_[i + 1]);
      ++i;
    } else if (argv_[i].rfind(name + "=", 0) == 0) {
      used_[i] = true;
      out.push_back(argv_[i].substr(name.size() + 1));
    }
  }
  return out;
}

std::optional<double> Args::Number(const std::string& name) {
  const auto s = Option(name);
  if (!s) return std::nullopt;
  try {
    std::size_t pos = 0;
    const double v = std::stod(*s, &pos);
    if (pos != s->size()) throw std::invalid_argument("trailing");
    return v;
  } catch (const std::exception&) {
    Usage(command_, "option " + name + " needs a number", "'" + *s + "'", "");
  }
}

std::vector<std::string> Args::Positionals() {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < argv_.size(); ++i) {
    if (used_[i]) continue;
    if (argv_[i].rfind("--", 0) == 0 && argv_[i].size() > 2)
      Usage(command_, "unknown option", "'" + argv_[i] + "'", "");
    out.push_back(argv_[i]);
  }
  return out;
}

std::string CaseSource(Args& args) {
  const auto preset = args.Option("--preset");
  const auto positionals = args.Positionals();
  if (preset && !positionals.empty())
    Usage(args.command(), "give either CASE.toml or --preset NAME, not both", "'" + positionals[0] + "'", "");
  if (preset) return *preset;
  if (positionals.empty())
    Usage(args.command(), "missing case", "", "give CASE.toml or --preset NAME (see 'underride presets')");
  if (positionals.size() > 1) Usage(args.command(), "too many arguments", "'" + positionals[1] + "'", "");
  if (!std::filesystem::exists(positionals[0])) {
    InputError::Detail d;
    d.where = {positionals[0], 0};
    d.problem = "case file not found";
    d.hint = "check the path, or use --preset NAME (see 'underride presets')";
    throw UsageError(d);
  }
  return positionals[0];
}

void MakeDirectory(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(InputError::Detail{{dir, 0}, "--out", "cannot create directory", ec.message(), "", ""});
}

void WriteText(const std::string& path, const std::string& text) {
  const auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) MakeDirectory(parent.string());
  std::ofstream out(path);
  if (!out) throw InputError(InputError::Detail{{path, 0}, "", "cannot write file", "", "", ""});
  out << text;
}

std::string PlotPath(const std::optional<std::string>& plot, const std::optional<std::string>& out_dir,
                     const std::string& in_dir_name, const std::string& bare_name) {
  if (plot && !plot->empty()) return *plot;
  if (out_dir) return (std::filesystem::path(*out_dir) / in_dir_name).string();
  return bare_name.empty() ? in_dir_name : bare_name;
}

void WritePulseField(JsonWriter& w, const std::vector<double>& t, const std::vector<double>& a) {
  if (t.size() < 2) return;
  criteria::PulseOptions po{.cfc = 60};
  po.filter.padding = criteria::CfcPadding::kZero;
  for (const char* check : {"thesis-32g", "fmvss208-head-36g", "fmvss208-chest-3ms", "fmvss208-hic15"})
    po.thresholds.push_back(criteria::ParseThreshold(check));
  w.Key("pulse");
  criteria::WritePulseJson(w, criteria::AnalyzePulse(t, a, po));
}

void RunPlot(const std::string& script_name, const std::vector<std::string>& script_args) {
  const char* py_env = std::getenv("UNDERRIDE_PYTHON");
  const std::string py = py_env != nullptr && *py_env ? py_env : UNDERRIDE_PYTHON_EXECUTABLE;
  const std::string script = std::string(UNDERRIDE_PYTHON_SOURCE_DIR) + "/underride/" + script_name;
  const auto quote = [](const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  };
  std::string cmd = quote(py) + " " + quote(script);
  for (const auto& a : script_args) cmd += " " + quote(a);
  const int rc = std::system(cmd.c_str());
  if (rc != 0)
    throw InputError(InputError::Detail{{"--plot", 0}, "", "plotting failed", cmd, "",
                                        "the plot needs Python with matplotlib (set UNDERRIDE_PYTHON)"});
}

}  // namespace underride::app
