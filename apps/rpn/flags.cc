#include "flags.h"

#include <charconv>
#include <cmath>
#include <sstream>

#include <fmt/format.h>

namespace rpn::cli {

FlagParser::FlagParser(std::string command, std::string usage, std::string summary)
    : command_(std::move(command)), usage_(std::move(usage)), summary_(std::move(summary)) {}

FlagParser& FlagParser::value(std::string name, std::string help, std::string default_value) {
  specs_.push_back({std::move(name), std::move(help), std::move(default_value), true});
  return *this;
}

FlagParser& FlagParser::toggle(std::string name, std::string help) {
  specs_.push_back({std::move(name), std::move(help), "", false});
  return *this;
}

FlagParser& FlagParser::positional(int min, int max, std::string help) {
  min_positional_ = min;
  max_positional_ = max;
  positional_help_ = std::move(help);
  return *this;
}

const FlagParser::Spec* FlagParser::find(std::string_view name) const {
  for (const auto& s : specs_) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

std::string FlagParser::help() const {
  std::string out = fmt::format("usage: rpn {} {}\n\n{}\n", command_, usage_, summary_);
  if (!positional_help_.empty()) out += fmt::format("\narguments:\n  {}\n", positional_help_);
  out += "\noptions:\n";
  for (const auto& s : specs_) {
    std::string left = "--" + s.name + (s.takes_value ? " VALUE" : "");
    std::string right = s.help;
    if (!s.default_value.empty()) right += fmt::format(" (default {})", s.default_value);
    out += fmt::format("  {:<22} {}\n", left, right);
  }
  out += fmt::format("  {:<22} {}\n", "--help", "show this help");
  return out;
}

Result<Flags> FlagParser::parse(const std::vector<std::string>& args) const {
  Flags flags;
  flags.command_ = command_;
  for (const auto& s : specs_) {
    if (!s.default_value.empty()) flags.defaults_.emplace_back(s.name, s.default_value);
  }
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      flags.help_ = true;
      return flags;
    }
    if (a.rfind("--", 0) != 0 || a == "--") {
      if (!a.empty() && a[0] == '-' && a.size() > 1 && !(a[1] >= '0' && a[1] <= '9')) {
        return Error{fmt::format("unknown option '{}' (see rpn {} --help)", a, command_)};
      }
      flags.positional_.push_back(a);
      continue;
    }
    std::string name = a.substr(2);
    std::optional<std::string> inline_value;
    if (const auto eq = name.find('='); eq != std::string::npos) {
      inline_value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    const Spec* spec = find(name);
    if (spec == nullptr) {
      std::string valid;
      for (const auto& s : specs_) valid += (valid.empty() ? "--" : ", --") + s.name;
      return Error{fmt::format("unknown option '--{}' (valid: {})", name, valid)};
    }
    for (const auto& [given, v] : flags.given_) {
      if (given == name) return Error{fmt::format("option '--{}' given twice", name)};
    }
    if (!spec->takes_value) {
      if (inline_value) return Error{fmt::format("option '--{}' takes no value", name)};
      flags.given_.emplace_back(name, "");
      continue;
    }
    if (!inline_value) {
      if (i + 1 >= args.size()) return Error{fmt::format("option '--{}' needs a value", name)};
      inline_value = args[++i];
    }
    flags.given_.emplace_back(name, *inline_value);
  }
  const int n = static_cast<int>(flags.positional_.size());
  if (n < min_positional_ || n > max_positional_) {
    if (max_positional_ == 0) {
      return Error{fmt::format("unexpected argument '{}' (see rpn {} --help)",
                               flags.positional_.front(), command_)};
    }
    return Error{fmt::format("expected {} argument{} ({}), got {}",
                             min_positional_ == max_positional_
                                 ? std::to_string(min_positional_)
                                 : fmt::format("{} to {}", min_positional_, max_positional_),
                             max_positional_ == 1 ? "" : "s", positional_help_, n)};
  }
  return flags;
}

bool Flags::has(std::string_view name) const {
  for (const auto& [n, v] : given_) {
    if (n == name) return true;
  }
  return false;
}

std::optional<std::string> Flags::get(std::string_view name) const {
  for (const auto& [n, v] : given_) {
    if (n == name) return v;
  }
  for (const auto& [n, v] : defaults_) {
    if (n == name) return v;
  }
  return std::nullopt;
}

Result<std::string> Flags::require(std::string_view name) const {
  auto v = get(name);
  if (!v || v->empty()) return Error{fmt::format("option '--{}' is required", name)};
  return *v;
}

Result<int64_t> Flags::get_int(std::string_view name, int64_t min, int64_t max) const {
  auto s = require(name);
  if (!s.ok()) return s.error();
  int64_t v = 0;
  const auto* end = s->data() + s->size();
  const auto [ptr, ec] = std::from_chars(s->data(), end, v);
  if (ec != std::errc() || ptr != end) {
    return Error{fmt::format("option '--{}': '{}' is not a whole number", name, *s)};
  }
  if (v < min || v > max) {
    return Error{fmt::format("option '--{}': {} is outside [{}, {}]", name, v, min, max)};
  }
  return v;
}

Result<uint64_t> Flags::get_seed(std::string_view name) const {
  auto s = require(name);
  if (!s.ok()) return s.error();
  uint64_t v = 0;
  const auto* end = s->data() + s->size();
  const auto [ptr, ec] = std::from_chars(s->data(), end, v);
  if (ec == std::errc::result_out_of_range) {
    return Error{fmt::format("option '--{}': {} is outside [0, 18446744073709551615]", name, *s)};
  }
  if (ec != std::errc() || ptr != end) {
    return Error{fmt::format("option '--{}': '{}' is not a whole number", name, *s)};
  }
  return v;
}

Result<double> Flags::get_double(std::string_view name, double min, double max) const {
  auto s = require(name);
  if (!s.ok()) return s.error();
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(*s, &used);
  } catch (...) {
    used = 0;
  }
  if (used != s->size() || !std::isfinite(v)) {
    return Error{fmt::format("option '--{}': '{}' is not a number", name, *s)};
  }
  if (v < min || v > max) {
    return Error{fmt::format("option '--{}': {} is outside [{}, {}]", name, v, min, max)};
  }
  return v;
}

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) out.push_back(item);
  return out;
}

FlagReader& FlagReader::read(std::string_view name, double& field, double min, double max) {
  if (auto v = step(flags_.get_double(name, min, max))) field = *v;
  return *this;
}

FlagReader& FlagReader::read_seed(std::string_view name, uint64_t& field) {
  if (auto v = step(flags_.get_seed(name))) field = *v;
  return *this;
}

FlagReader& FlagReader::require(std::string_view name, std::string& field) {
  if (auto v = step(flags_.require(name))) field = std::move(*v);
  return *this;
}

FlagReader& FlagReader::require(std::string_view name, std::filesystem::path& field) {
  if (auto v = step(flags_.require(name))) field = std::move(*v);
  return *this;
}

}  // namespace rpn::cli
