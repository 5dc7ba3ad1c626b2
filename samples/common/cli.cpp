// Argument parsing and error plumbing of the sample tools (cli.h).
#include "cli.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <sstream>

namespace cli {

Args::Args(std::string command, std::string synopsis, std::string description)
    : command_(std::move(command)), synopsis_(std::move(synopsis)), description_(std::move(description)) {
  flag("--help", "show this help and exit");
}

Args& Args::positional(const std::string& name, const std::string& help) {
  positionals_.emplace_back(name, help);
  return *this;
}

Args& Args::option(const std::string& name, const std::string& value_name, const std::string& help,
                   std::optional<std::string> default_value, bool repeatable) {
  options_.push_back({name, value_name, help, std::move(default_value), false, repeatable});
  return *this;
}

Args& Args::flag(const std::string& name, const std::string& help) {
  options_.push_back({name, "", help, std::nullopt, true, false});
  return *this;
}

namespace {

/// "-x", "--name", "--name=v": an option; "-0.5", "-.5", "-": values.
bool is_option(const std::string& a) {
  return a.size() > 1 && a[0] == '-' && !std::isdigit(static_cast<unsigned char>(a[1])) && a[1] != '.';
}

}  // namespace

bool Args::parse(const std::vector<std::string>& argv) {
  std::size_t next_positional = 0;
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a == "--help" || a == "-h") {
      std::cout << help();
      return false;
    }
    if (is_option(a)) {
      std::string name = a, inline_value;
      bool has_inline = false;
      if (auto eq = a.find('='); eq != std::string::npos) {
        name = a.substr(0, eq), inline_value = a.substr(eq + 1), has_inline = true;
      }
      const Opt* opt = nullptr;
      for (const Opt& o : options_)
        if (o.name == name) opt = &o;
      if (!opt) throw UsageError{command_ + ": unknown option " + name + " (see " + command_ + " --help)"};
      if (opt->is_flag) {
        flags_[name] = true;
        continue;
      }
      std::string value;
      if (has_inline) {
        value = inline_value;
      } else {
        if (i + 1 >= argv.size()) throw UsageError{command_ + ": " + name + " needs a value"};
        value = argv[++i];
      }
      if (!opt->repeatable && values_.count(name))
        throw UsageError{command_ + ": " + name + " given twice"};
      values_[name].push_back(value);
      // Repeatable options take following bare values too (--roi a b c).
      if (opt->repeatable)
        while (i + 1 < argv.size() && !is_option(argv[i + 1])) values_[name].push_back(argv[++i]);
      continue;
    }
    if (next_positional >= positionals_.size())
      throw UsageError{command_ + ": unexpected argument '" + a + "'"};
    values_[positionals_[next_positional++].first].push_back(a);
  }
  if (next_positional < positionals_.size())
    throw UsageError{command_ + ": missing " + positionals_[next_positional].first + " (see " + command_ +
                     " --help)"};
  for (const Opt& o : options_)
    if (!o.is_flag && o.default_value && !values_.count(o.name)) values_[o.name].push_back(*o.default_value);
  return true;
}

const std::string& Args::get(const std::string& name) const {
  static const std::string empty;
  auto it = values_.find(name);
  return it == values_.end() || it->second.empty() ? empty : it->second.front();
}

bool Args::has(const std::string& name) const { return values_.count(name) > 0; }

const std::vector<std::string>& Args::all(const std::string& name) const {
  static const std::vector<std::string> none;
  auto it = values_.find(name);
  return it == values_.end() ? none : it->second;
}

bool Args::flag_set(const std::string& name) const {
  auto it = flags_.find(name);
  return it != flags_.end() && it->second;
}

double Args::number(const std::string& name) const {
  const std::string& s = get(name);
  try {
    std::size_t used = 0;
    const double v = std::stod(s, &used);
    if (used != s.size() || !std::isfinite(v)) throw std::invalid_argument(s);
    return v;
  } catch (const std::exception&) {
    throw UsageError{command_ + ": " + name + " expects a number, got '" + s + "'"};
  }
}

std::string Args::help() const {
  std::ostringstream o;
  o << "usage: " << synopsis_ << "\n\n" << description_ << "\n";
  if (!positionals_.empty()) {
    o << "\narguments:\n";
    for (const auto& [n, h] : positionals_) o << "  " << n << "\n      " << h << "\n";
  }
  o << "\noptions:\n";
  for (const Opt& opt : options_) {
    o << "  " << opt.name << (opt.value_name.empty() ? "" : " " + opt.value_name) << "\n      " << opt.help;
    if (opt.default_value) o << " (default: " << *opt.default_value << ")";
    o << "\n";
  }
  return o.str();
}

void print_json(const nlohmann::json& j) { std::cout << j.dump() << std::endl; }

void check_output(const std::filesystem::path& out, bool force) {
  if (std::filesystem::exists(out) && !force) throw Failure{out.string() + ": exists (use --force to overwrite)"};
  // Fail before the work, not after it, when OUT's folder cannot hold it.
  const std::filesystem::path parent = out.parent_path();
  std::error_code ec;
  if (!parent.empty() && !std::filesystem::is_directory(parent, ec))
    throw Failure{out.string() + ": cannot write (" +
                  (std::filesystem::exists(parent, ec) ? "Not a directory" : "No such file or directory") + ")"};
}

std::vector<double> parse_numbers(const std::string& s, const std::string& what) {
  std::string t = s;
  for (char& c : t)
    if (c == ',') c = ' ';
  std::istringstream in(t);
  std::vector<double> v;
  std::string tok;
  while (in >> tok) {
    std::size_t used = 0;
    double x = 0;
    try {
      x = std::stod(tok, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != tok.size() || !std::isfinite(x)) throw UsageError{what + ": '" + s + "' is not a list of numbers"};
    v.push_back(x);
  }
  return v;
}

std::array<double, 3> parse_vec3(const std::string& s, const std::string& what) {
  std::vector<double> v;
  try {
    v = parse_numbers(s, what);
  } catch (const UsageError&) {
  }
  if (v.size() != 3) throw UsageError{what + ": '" + s + "' is not a point x,y,z"};
  return {v[0], v[1], v[2]};
}

void parse_size(const std::string& s, std::uint32_t lo, std::uint32_t hi, std::uint32_t& w, std::uint32_t& h,
                const std::string& what) {
  unsigned a = 0, b = 0;
  char x = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%u%c%u%c", &a, &x, &b, &extra) != 3 || x != 'x' || a < lo || b < lo || a > hi || b > hi)
    throw UsageError{what + " must be WxH with " + std::to_string(lo) + " <= W, H <= " + std::to_string(hi) +
                     " (got '" + s + "')"};
  w = a, h = b;
}

int run_tool(const std::string& tool, const std::string& command, bool json, const std::function<int()>& body) {
  const std::string name = command.empty() ? tool : tool + " " + command;
  try {
    return body();
  } catch (const UsageError& e) {
    std::fprintf(stderr, "%s%s\n", command.empty() ? "" : (tool + " ").c_str(), e.message.c_str());
    if (json) print_json({{"error", e.message}});
    return 2;
  } catch (const Failure& e) {
    std::fprintf(stderr, "%s: %s\n", name.c_str(), e.message.c_str());
    if (json) print_json({{"error", e.message}});
    return e.code;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: internal error: %s\n", name.c_str(), e.what());
    if (json) print_json({{"error", std::string("internal error: ") + e.what()}});
    return 3;
  }
}

int run_main(const char* tool, int argc, char** argv, int (*body)(const std::vector<std::string>&)) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  return run_tool(tool, "", false, [&] { return body(args); });
}

}  // namespace cli
