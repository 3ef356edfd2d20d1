#pragma once
/// @file cli.hpp
/// Shared command-line plumbing of the `underride` front end: a small option parser whose errors
/// are usage errors (exit 2), case-source resolution, and output helpers. Each sub-command lives
/// in apps/cmd_<name>.cpp as namespace underride::app::cmd_<name> { Run, kSummary, kUsage }.
#include <optional>
#include <string>
#include <vector>

#include "underride/common/error.hpp"

namespace underride {
class JsonWriter;
}

namespace underride::app {

/// A usage error: wrong or missing options. The front end prints it with the usage and exits 2.
class UsageError : public InputError {
 public:
  using InputError::InputError;
};

class Args {
 public:
  Args(std::string command, std::vector<std::string> argv)
      : command_(std::move(command)), argv_(std::move(argv)), used_(argv_.size(), false) {}
  /// A boolean flag such as --json.
  bool Flag(const std::string& name);
  /// --name VALUE or --name=VALUE (last one wins).
  std::optional<std::string> Option(const std::string& name);
  /// A flag that may carry a value: --plot or --plot=FILE. Returns "" for the bare flag.
  std::optional<std::string> OptionalValue(const std::string& name);
  /// Every occurrence of --name VALUE.
  std::vector<std::string> Multi(const std::string& name);
  /// Remaining positional arguments; call after all options; rejects unknown options.
  std::vector<std::string> Positionals();
  /// Parses a number option with a clear usage error.
  std::optional<double> Number(const std::string& name);
  [[nodiscard]] const std::string& command() const { return command_; }

 private:
  std::string command_;
  std::vector<std::string> argv_;
  std::vector<bool> used_;
};

/// Case source from `CASE.toml` or `--preset NAME`: the path or preset name. Reads the remaining
/// positionals, so call it after every other option.
std::string CaseSource(Args& args);

/// Writes text to a file, creating parent directories; throws InputError on failure.
void WriteText(const std::string& path, const std::string& text);
/// Makes a directory (and parents); throws InputError on failure.
void MakeDirectory(const std::string& dir);
/// Writes "pulse": the occupant-severity metrics (issue 6) of an acceleration history a(t) in
/// m/s² — CFC 60 with zero start-up padding (solver pulses start with a step at impact), HIC,
/// 3 ms clip, ΔV, OLC, ASI, THIV, PHD and the thesis's and FMVSS 208's pass/fail limits.
void WritePulseField(JsonWriter& w, const std::vector<double>& t, const std::vector<double>& a);

/// The PNG of `--plot [FILE]`: FILE when given, else DIR/`in_dir_name` with `--out DIR`, else
/// `bare_name` (default: `in_dir_name`) in the working directory.
std::string PlotPath(const std::optional<std::string>& plot, const std::optional<std::string>& out_dir,
                     const std::string& in_dir_name, const std::string& bare_name = {});

/// events.csv (`t,kind,value`) of a run whose events carry t, kind and value.
template <class Events>
std::string EventsCsv(const Events& events) {
  std::string ev = "t,kind,value\n";
  for (const auto& e : events) ev += std::to_string(e.t) + "," + e.kind + "," + std::to_string(e.value) + "\n";
  return ev;
}

/// Runs a plotting script of the Python package (python/underride/<script>, matplotlib) with
/// `script_args`; $UNDERRIDE_PYTHON overrides the interpreter found at configure time. A failure
/// is an InputError naming the command and the hint.
void RunPlot(const std::string& script, const std::vector<std::string>& script_args);
/// RunPlot("plotting.py", ...): the impact and sweep figures.
inline void RunPlot(const std::vector<std::string>& script_args) { RunPlot("plotting.py", script_args); }

}  // namespace underride::app
