#include "tools_budget.hpp"

#include <nlohmann/json.hpp>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <system_error>

#include <overcast/format/json_depth.hpp>
#include "tools_json.hpp"

namespace overcast::tools {
namespace {

using format::Error;
using format::ErrorCode;

Error bad(std::string message) { return Error{ErrorCode::kInvalidArgument, 0, std::move(message)}; }

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& ch : out) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

std::optional<Category> category_from_key(std::string_view key) {
  for (int i = 0; i < kCategoryCount; ++i) {
    if (category_key(static_cast<Category>(i)) == key) return static_cast<Category>(i);
  }
  return std::nullopt;
}

std::string known_keys() {
  std::string s;
  for (int i = 0; i < kCategoryCount; ++i) {
    if (i) s += ", ";
    s += category_key(static_cast<Category>(i));
  }
  return s + ", gpu";
}

// The limit a key names (a category, or "gpu"); null for an unknown key.
std::optional<std::uint64_t>* limit_for_key(Budget& b, std::string_view key) {
  if (key == "gpu") return &b.gpu;
  const auto cat = category_from_key(key);
  return cat ? &b[*cat] : nullptr;
}

// Bytes from a JSON value: a non-negative integer or a string with a unit.
format::Result<std::uint64_t> bytes_from_json(const nlohmann::json& v, const std::string& where) {
  if (v.is_string()) {
    auto r = parse_byte_size(v.get<std::string>());
    if (!r) return bad(where + ": " + r.error().message);
    return r;
  }
  if (v.is_number_integer() || v.is_number_float()) {
    const double d = v.get<double>();
    if (!std::isfinite(d) || d < 0.0) {
      return bad(where + " is negative (" + describe_json(v) + "); a budget is a byte count >= 0");
    }
    if (d >= 9.2e18) return bad(where + " is too large (" + describe_json(v) + ")");
    if (v.is_number_unsigned()) return v.get<std::uint64_t>();
    return static_cast<std::uint64_t>(std::floor(d));
  }
  return bad(where + " must be a byte count (number, or string like \"8MiB\"), got " + describe_json(v));
}

}  // namespace

std::string_view category_key(Category c) {
  switch (c) {
    case Category::kProbes: return "probes";
    case Category::kOcclusion: return "occlusion";
    case Category::kVertexLighting: return "vertex_lighting";
    case Category::kAtlas: return "atlas";
    case Category::kTotal: return "total";
  }
  return "?";
}

std::string_view category_label(Category c) {
  switch (c) {
    case Category::kProbes: return "probes";
    case Category::kOcclusion: return "occlusion";
    case Category::kVertexLighting: return "vertex lighting";
    case Category::kAtlas: return "atlas";
    case Category::kTotal: return "total";
  }
  return "?";
}

format::Result<std::uint64_t> parse_byte_size(std::string_view text) {
  const std::string_view t = trim(text);
  const std::string quoted = "'" + std::string(text) + "'";
  if (t.empty()) return bad("empty byte count");
  // Number part: digits with an optional fraction; a sign is rejected explicitly so the message
  // can say "negative" rather than "not a number".
  if (t.front() == '-') return bad("byte count " + quoted + " is negative");
  std::size_t i = 0;
  if (t[i] == '+') ++i;
  const std::size_t num_begin = i;
  bool digits = false;
  while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) { ++i; digits = true; }
  if (i < t.size() && t[i] == '.') {
    ++i;
    while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) { ++i; digits = true; }
  }
  if (!digits) return bad("byte count " + quoted + " does not start with a number");
  const std::string number(t.substr(num_begin, i - num_begin));
  const std::string unit = lower(trim(t.substr(i)));
  double scale = 1.0;
  if (unit.empty() || unit == "b") scale = 1.0;
  else if (unit == "kb") scale = 1e3;
  else if (unit == "mb") scale = 1e6;
  else if (unit == "gb") scale = 1e9;
  else if (unit == "tb") scale = 1e12;
  // A letter alone is binary, as `ls -h`, `dd` and --max-memory have always read it ("512M").
  else if (unit == "kib" || unit == "k") scale = 1024.0;
  else if (unit == "mib" || unit == "m") scale = 1024.0 * 1024.0;
  else if (unit == "gib" || unit == "g") scale = 1024.0 * 1024.0 * 1024.0;
  else if (unit == "tib" || unit == "t") scale = 1024.0 * 1024.0 * 1024.0 * 1024.0;
  else return bad("byte count " + quoted + " has an unknown unit (use B, KB, MB, GB, KiB, MiB, GiB, or K, M, G alone: binary)");
  // Integers without a unit are parsed exactly (doubles lose bytes above 2^53).
  if (scale == 1.0 && number.find('.') == std::string::npos) {
    std::uint64_t v = 0;
    for (char ch : number) {
      const auto d = static_cast<std::uint64_t>(ch - '0');
      if (v > (UINT64_C(9223372036854775807) - d) / 10) return bad("byte count " + quoted + " is too large");
      v = v * 10 + d;
    }
    return v;
  }
  const double value = std::strtod(number.c_str(), nullptr) * scale;
  if (!std::isfinite(value) || value >= 9.2e18) return bad("byte count " + quoted + " is too large");
  return static_cast<std::uint64_t>(std::floor(value));
}

std::string format_bytes(std::uint64_t bytes) {
  if (bytes < 1024) return std::to_string(bytes) + " B";
  static const char* const kUnits[] = {"KiB", "MiB", "GiB", "TiB", "PiB"};
  double v = static_cast<double>(bytes) / 1024.0;
  int u = 0;
  while (v >= 1024.0 && u < 4) { v /= 1024.0; ++u; }
  char buf[32];
  std::snprintf(buf, sizeof buf, v < 10.0 ? "%.2f %s" : (v < 100.0 ? "%.1f %s" : "%.0f %s"), v, kUnits[u]);
  return buf;
}

Budget ps4_budget() {
  // spec/budgets.md: 48 MiB of the ~4.5 GiB a PS4 guarantees to a game (1/96, about 1 %), split
  // by what a dense open level of the talk's kind needs resident.
  constexpr std::uint64_t kMiB = std::uint64_t{1024} * 1024u;
  Budget b;
  b[Category::kProbes] = 16 * kMiB;
  b[Category::kOcclusion] = 4 * kMiB;
  b[Category::kVertexLighting] = 24 * kMiB;
  b[Category::kAtlas] = 4 * kMiB;
  b[Category::kTotal] = 48 * kMiB;
  b.gpu = 32 * kMiB;
  b.source = "ps4 preset";
  return b;
}

format::Result<Budget> parse_budget_json(std::string_view json_text, const std::string& name) {
  if (const std::string deep = format::json_nesting_problem(json_text); !deep.empty()) return bad(name + ": " + deep);
  nlohmann::json doc = nlohmann::json::parse(json_text, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) return bad(name + ": not valid JSON");
  if (!doc.is_object()) return bad(name + ": a budget file must be a JSON object");
  Budget budget;
  budget.source = name;
  if (auto it = doc.find("preset"); it != doc.end()) {
    if (!it->is_string() || it->get<std::string>() != "ps4") {
      return bad(name + ": unknown preset " + describe_json(*it) + " (this build knows \"ps4\")");
    }
    budget = ps4_budget();
    budget.source = name + " (from the ps4 preset)";
  }
  bool any = false;
  for (auto it = doc.begin(); it != doc.end(); ++it) {
    if (it.key() == "preset" || it.key() == "$comment") continue;
    std::optional<std::uint64_t>* limit = limit_for_key(budget, it.key());
    if (!limit) return bad(name + ": unknown budget key '" + it.key() + "' (known: " + known_keys() + ", preset)");
    auto bytes = bytes_from_json(it.value(), name + ": budget '" + it.key() + "'");
    if (!bytes) return bytes.error();
    *limit = *bytes;
    any = true;
  }
  if (!any && !doc.contains("preset")) {
    return bad(name + ": the budget names no category (known: " + known_keys() + ", preset)");
  }
  return budget;
}

format::Result<Budget> parse_budget_argument(const std::string& argument) {
  const std::string_view arg = trim(argument);
  if (arg.empty()) return bad("--budget is empty");
  // Preset, optionally with overrides: ps4:probes=8MiB,total=64MiB
  if (lower(arg.substr(0, 3)) == "ps4" && (arg.size() == 3 || arg[3] == ':')) {
    Budget b = ps4_budget();
    if (arg.size() == 3) return b;
    std::string_view rest = arg.substr(4);
    while (!rest.empty()) {
      const std::size_t comma = rest.find(',');
      const std::string_view item = trim(rest.substr(0, comma));
      rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
      const std::size_t eq = item.find('=');
      if (eq == std::string_view::npos) {
        return bad("--budget '" + argument + "': override '" + std::string(item) + "' is not key=size");
      }
      const std::string key(trim(item.substr(0, eq)));
      std::optional<std::uint64_t>* limit = limit_for_key(b, key);
      if (!limit) return bad("--budget '" + argument + "': unknown budget key '" + key + "' (known: " + known_keys() + ")");
      auto bytes = parse_byte_size(item.substr(eq + 1));
      if (!bytes) return bad("--budget '" + argument + "': " + key + ": " + bytes.error().message);
      *limit = *bytes;
    }
    b.source = "ps4 preset with overrides";
    return b;
  }
  // A byte count: digits first and no path separator or .json suffix.
  const bool looks_numeric = std::isdigit(static_cast<unsigned char>(arg.front())) || arg.front() == '-' ||
                             arg.front() == '+' || arg.front() == '.';
  if (looks_numeric && arg.find('/') == std::string_view::npos && !arg.ends_with(".json")) {
    auto bytes = parse_byte_size(arg);
    if (!bytes) return bad("--budget: " + bytes.error().message);
    Budget b;
    b[Category::kTotal] = *bytes;
    b.source = "--budget " + std::string(arg);
    return b;
  }
  std::ifstream in(std::string(arg), std::ios::binary);
  if (!in) {
    return bad("--budget '" + std::string(arg) +
               "' is not a byte count (like 48MiB), not the preset ps4, and not a readable budget file");
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_budget_json(ss.str(), std::string(arg));
}

}  // namespace overcast::tools
