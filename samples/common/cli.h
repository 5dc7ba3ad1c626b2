// samples/common/cli.h — what every tool of samples/ shares: argument parsing,
// --help, --json, one-line errors and exit codes, value parsers.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace cli {

/// A tiny declarative argument parser: options with values, flags, positionals.
class Args {
 public:
  Args(std::string command, std::string synopsis, std::string description);
  Args& positional(const std::string& name, const std::string& help);
  Args& option(const std::string& name, const std::string& value_name, const std::string& help,
               std::optional<std::string> default_value = std::nullopt, bool repeatable = false);
  Args& flag(const std::string& name, const std::string& help);

  /// Parses argv; on --help prints the help and returns false with exit 0;
  /// on an error throws UsageError.
  bool parse(const std::vector<std::string>& argv);

  const std::string& get(const std::string& positional_or_option) const;
  bool has(const std::string& name) const;
  const std::vector<std::string>& all(const std::string& option) const;
  bool flag_set(const std::string& name) const;
  double number(const std::string& name) const;  ///< throws UsageError if not a number
  std::string help() const;

 private:
  struct Opt {
    std::string name, value_name, help;
    std::optional<std::string> default_value;
    bool is_flag = false, repeatable = false;
  };
  std::string command_, synopsis_, description_;
  std::vector<std::pair<std::string, std::string>> positionals_;
  std::vector<Opt> options_;
  std::map<std::string, std::vector<std::string>> values_;
  std::map<std::string, bool> flags_;
};

struct UsageError {
  std::string message;
};

/// Runtime failure with a one-line reason (bad input, I/O).
struct Failure {
  std::string message;
  int code = 1;
};

/// Prints one JSON object on stdout.
void print_json(const nlohmann::json& j);

/// Refuses OUT before any work is done: it exists and `force` is not set, or
/// its folder is missing or not a folder (Failure naming OUT).
void check_output(const std::filesystem::path& out, bool force);

/// "x,y,z" (or "x y z") -> three finite numbers; UsageError naming `what`.
std::array<double, 3> parse_vec3(const std::string& s, const std::string& what);
/// "a,b,c" -> numbers (any count, each finite); UsageError naming `what`.
std::vector<double> parse_numbers(const std::string& s, const std::string& what);
/// "WxH" with lo <= W, H <= hi; UsageError naming `what`.
void parse_size(const std::string& s, std::uint32_t lo, std::uint32_t hi, std::uint32_t& w, std::uint32_t& h,
                const std::string& what);

/// Runs a tool's main body and turns its exceptions into one line on stderr
/// and an exit code. NAME is "TOOL COMMAND" ("rtmesh lod") or "TOOL"
/// ("lod_strip"). UsageError (whose message starts with the command, as Args
/// writes it) -> "TOOL MESSAGE", exit 2; Failure -> "NAME: MESSAGE", its code;
/// any other exception -> "NAME: internal error: ...", exit 3. With `json`,
/// the error is also printed as {"error": ...} on stdout.
int run_tool(const std::string& tool, const std::string& command, bool json, const std::function<int()>& body);
/// main() of a one-command tool: run_tool(tool, "", false, body(argv[1..])).
int run_main(const char* tool, int argc, char** argv, int (*body)(const std::vector<std::string>&));

}  // namespace cli
