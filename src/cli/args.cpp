#include "cli/args.hpp"

#include <omp.h>

#include <sched.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <system_error>

#include "core/error.hpp"

namespace efference::cli {

ArgParser::ArgParser(std::string usage, std::string description)
    : usage_(std::move(usage)), description_(std::move(description)) {}

void ArgParser::option(const std::string& name, const std::string& metavar, const std::string& help,
                       std::optional<std::string> def, bool repeatable) {
  opts_.push_back({name, Opt{metavar, help, std::move(def), false, repeatable}});
}

void ArgParser::flag(const std::string& name, const std::string& help) {
  opts_.push_back({name, Opt{"", help, std::nullopt, true, false}});
}

void ArgParser::positional(const std::string& name, const std::string& help, bool required,
                           bool variadic) {
  pos_.push_back({name, help, required, variadic});
}

std::string ArgParser::help() const {
  std::string s = "usage: " + usage_ + "\n\n" + description_ + "\n";
  if (!pos_.empty()) {
    s += "\narguments:\n";
    for (const auto& p : pos_)
      s += "  " + p.name + std::string(p.name.size() < 22 ? 22 - p.name.size() : 1, ' ') + p.help +
           "\n";
  }
  s += "\noptions:\n";
  for (const auto& [name, o] : opts_) {
    std::string left = "--" + name + (o.is_flag ? "" : " " + o.metavar);
    s += "  " + left + std::string(left.size() < 22 ? 22 - left.size() : 1, ' ') + o.help;
    if (o.def) s += " (default " + *o.def + ")";
    if (o.repeatable) s += " (repeatable)";
    s += "\n";
  }
  s += "  --help                show this help\n";
  return s;
}

bool ArgParser::parse(const Args& args) {
  std::size_t npos = 0;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      std::fputs(help().c_str(), stdout);
      return false;
    }
    if (a.rfind("--", 0) == 0 && a.size() > 2) {
      std::string name = a.substr(2), value;
      bool inline_value = false;
      if (auto eq = name.find('='); eq != std::string::npos) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
        inline_value = true;
      }
      const Opt* opt = nullptr;
      for (const auto& [n, o] : opts_)
        if (n == name) opt = &o;
      if (!opt) throw UsageError("unknown option --" + name + " (see --help)");
      if (opt->is_flag) {
        if (inline_value) throw UsageError("--" + name + " takes no value");
        values_[name].push_back("1");
        continue;
      }
      if (!inline_value) {
        if (i + 1 >= args.size()) throw UsageError("--" + name + " needs a value " + opt->metavar);
        value = args[++i];
      }
      if (value.empty())
        throw UsageError("--" + name + ": expected " + opt->metavar + ", got an empty value");
      if (!opt->repeatable && values_.count(name)) throw UsageError("--" + name + " given twice");
      values_[name].push_back(value);
      continue;
    }
    if (npos >= pos_.size()) {
      if (!pos_.empty() && pos_.back().variadic) {
        values_[pos_.back().name].push_back(a);
        continue;
      }
      throw UsageError("unexpected argument '" + a + "' (see --help)");
    }
    if (a.empty())
      throw UsageError("argument " + pos_[npos].name + ": expected a value, got an empty one");
    values_[pos_[npos++].name].push_back(a);
  }
  for (std::size_t k = npos; k < pos_.size(); ++k)
    if (pos_[k].required) throw UsageError("missing argument " + pos_[k].name + " (see --help)");
  for (const auto& [n, o] : opts_)
    if (o.def && !values_.count(n)) values_[n].push_back(*o.def);
  return true;
}

bool ArgParser::has(const std::string& name) const { return values_.count(name) > 0; }

std::string ArgParser::get(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) throw UsageError("missing --" + name);
  return it->second.back();
}

std::vector<std::string> ArgParser::all(const std::string& name) const {
  auto it = values_.find(name);
  return it == values_.end() ? std::vector<std::string>{} : it->second;
}

long long ArgParser::get_int(const std::string& name, long long lo, long long hi) const {
  const std::string v = get(name);
  // from_chars, not strtoll: strtoll skips leading blanks and takes a '+', so ' 5' would pass
  // for 5; here the whole value is the number, or it is refused.
  long long x = 0;
  const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (v.empty() || ec != std::errc{} || end != v.data() + v.size() || x < lo || x > hi)
    throw UsageError("--" + name + ": expected an integer in [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "], got '" + v + "'");
  return x;
}

double ArgParser::get_double(const std::string& name) const {
  const std::string v = get(name);
  // from_chars in the general format: no leading blanks, no hex; every option that takes a
  // number means a finite one, so nan and inf are refused too.
  double x = 0;
  const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (v.empty() || ec != std::errc{} || end != v.data() + v.size() || !std::isfinite(x))
    throw UsageError("--" + name + ": expected a finite number, got '" + v + "'");
  return x;
}

std::string ArgParser::get_choice(const std::string& name,
                                  const std::vector<std::string>& allowed) const {
  std::string v = get(name);  // not const: returned by move
  if (std::find(allowed.begin(), allowed.end(), v) != allowed.end()) return v;
  std::string list;
  for (std::size_t i = 0; i < allowed.size(); ++i)
    list += (i == 0 ? "" : i + 1 == allowed.size() ? " or " : ", ") + allowed[i];
  throw UsageError("--" + name + ": expected " + list + ", got '" + v + "'");
}

void ArgParser::format_option(const std::string& def) {
  option("format", "FMT", "text or json", def);
}

void ArgParser::threshold_option() {
  option("threshold", "T",
         "mask threshold on the predicted flow, as a job's detect.threshold "
         "(default the reference's 0.001)");
}

float ArgParser::threshold(float def) const {
  if (!has("threshold")) return def;
  const double t = get_double("threshold");
  if (t < 0 || t > 1e6)
    throw UsageError("--threshold: expected a number in [0, 1e6], got '" + get("threshold") + "'");
  return static_cast<float>(t);
}

std::vector<int> apply_cpus(const ArgParser& p) {
  std::vector<int> cpus;
  const std::string v = p.has("cpus") ? p.get("cpus") : "";
  if (v.empty()) return cpus;
  cpu_set_t set;
  CPU_ZERO(&set);
  for (std::size_t at = 0; at <= v.size();) {
    const std::size_t comma = std::min(v.find(',', at), v.size());
    int c = -1;
    const auto [end, ec] = std::from_chars(v.data() + at, v.data() + comma, c);
    if (ec != std::errc{} || end != v.data() + comma || c < 0 || c >= CPU_SETSIZE)
      throw UsageError("--cpus: expected CPU numbers separated by commas, e.g. 0 or 0,1; got '" +
                       v + "'");
    CPU_SET(c, &set);
    cpus.push_back(c);
    at = comma + 1;
  }
  if (sched_setaffinity(0, sizeof set, &set) != 0)
    throw UsageError("--cpus " + v + ": cannot run there (" + std::strerror(errno) +
                     "); this machine has " + std::to_string(omp_get_num_procs()) +
                     " CPUs available");
  return cpus;
}

int apply_threads(const ArgParser& p) {
  int t = p.has("threads") ? static_cast<int>(p.get_int("threads", 0, 4096)) : 0;
  const int cores = omp_get_num_procs();  // the CPUs this process may run on
  if (t == 0) t = cores;
  if (t > cores) {
    // More threads than cores only take turns on them (and OpenMP's barriers spin).
    std::fprintf(stderr,
                 "note: --threads %d, but %d CPUs are available to this process: using %d\n", t,
                 cores, cores);
    t = cores;
  }
  omp_set_num_threads(t);
  omp_set_dynamic(0);
  return t;
}

}  // namespace efference::cli
