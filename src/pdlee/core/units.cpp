#include "pdlee/core/units.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <vector>

namespace pdlee {

std::string Dimension::str() const {
  static const char* names[4] = {"m", "kg", "s", "rad"};
  std::string out;
  for (int i = 0; i < 4; ++i) {
    if (e[i] == 0) continue;
    if (!out.empty()) out += ' ';
    out += names[i];
    if (e[i] != 1) out += fmt::format("^{}", e[i]);
  }
  return out.empty() ? "dimensionless" : out;
}

namespace {

struct UnitDef {
  const char* symbol;
  double factor;
  Dimension dim;
  bool prefixable;
};

// Base symbols; SI prefixes are applied to the prefixable ones.
const std::vector<UnitDef>& units() {
  static const std::vector<UnitDef> u = {
      {"m", 1.0, dim::length, true},
      {"g", 1e-3, dim::mass, true},
      {"s", 1.0, dim::time, true},
      {"Pa", 1.0, dim::pressure, true},
      {"N", 1.0, dim::force, true},
      {"J", 1.0, dim::energy, true},
      {"rad", 1.0, dim::angle, false},
      {"deg", std::numbers::pi / 180.0, dim::angle, false},
      {"min", 60.0, dim::time, false},
      {"h", 3600.0, dim::time, false},
      {"t", 1000.0, dim::mass, false},
      {"bar", 1e5, dim::pressure, false},
      {"rpm", 2.0 * std::numbers::pi / 60.0, dim::angular_velocity, false},
  };
  return u;
}

struct Prefix {
  const char* p;
  double f;
};
const Prefix kPrefixes[] = {{"G", 1e9},  {"M", 1e6},         {"k", 1e3},         {"c", 1e-2}, {"m", 1e-3},
                            {"u", 1e-6}, {"\xC2\xB5", 1e-6}, {"\xCE\xBC", 1e-6}, {"n", 1e-9}, {"p", 1e-12}};

std::optional<Quantity> symbol(std::string_view s) {
  for (const auto& u : units())
    if (s == u.symbol) return Quantity{u.factor, u.dim};
  for (const auto& pre : kPrefixes) {
    std::string_view p(pre.p);
    if (s.size() <= p.size() || s.substr(0, p.size()) != p) continue;
    auto rest = s.substr(p.size());
    for (const auto& u : units())
      if (u.prefixable && rest == u.symbol) return Quantity{pre.f * u.factor, u.dim};
  }
  return std::nullopt;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

}  // namespace

std::optional<Quantity> parse_unit(std::string_view unit, std::string* why) {
  unit = trim(unit);
  Quantity q{1.0, dim::none};
  if (unit.empty()) return q;
  int sign = +1;  // +1 multiplying, -1 after '/'
  size_t i = 0;
  bool expect_term = true;
  while (i < unit.size()) {
    char ch = unit[i];
    if (ch == ' ' || ch == '*' || ch == '.') {
      if (ch != ' ') expect_term = true;
      ++i;
      continue;
    }
    if (ch == '/') {
      if (sign < 0) {
        if (why) *why = fmt::format("unit '{}' has more than one '/'", unit);
        return std::nullopt;
      }
      sign = -1;
      expect_term = true;
      ++i;
      continue;
    }
    size_t j = i;
    while (j < unit.size() &&
           (std::isalpha(static_cast<unsigned char>(unit[j])) || static_cast<unsigned char>(unit[j]) >= 0x80))
      ++j;
    if (j == i) {
      if (why) *why = fmt::format("cannot read unit '{}' at '{}'", unit, unit.substr(i));
      return std::nullopt;
    }
    auto sym = symbol(unit.substr(i, j - i));
    if (!sym) {
      if (why) *why = fmt::format("unknown unit '{}' in '{}'", unit.substr(i, j - i), unit);
      return std::nullopt;
    }
    int power = 1;
    if (j < unit.size() && (unit[j] == '^' || std::isdigit(static_cast<unsigned char>(unit[j])) || unit[j] == '-')) {
      if (unit[j] == '^') ++j;
      size_t k = j;
      if (k < unit.size() && (unit[k] == '-' || unit[k] == '+')) ++k;
      while (k < unit.size() && std::isdigit(static_cast<unsigned char>(unit[k]))) ++k;
      auto res = std::from_chars(unit.data() + j, unit.data() + k, power);
      if (res.ec != std::errc() || k == j) {
        if (why) *why = fmt::format("bad exponent in unit '{}'", unit);
        return std::nullopt;
      }
      if (power > 12 || power < -12) {  // (no unit needs more; a larger one would overflow the dimension)
        if (why) *why = fmt::format("exponent {} in unit '{}' is beyond +-12", power, unit);
        return std::nullopt;
      }
      j = k;
    }
    power *= sign;
    q.value *= std::pow(sym->value, power);
    for (int d = 0; d < 4; ++d) q.dimension.e[d] += sym->dimension.e[d] * power;
    expect_term = false;
    i = j;
  }
  if (expect_term) {
    if (why) *why = fmt::format("unit '{}' ends with an operator", unit);
    return std::nullopt;
  }
  return q;
}

std::optional<Quantity> parse_quantity(std::string_view text, std::string* why) {
  text = trim(text);
  std::string buf(text);
  char* end = nullptr;
  double v = std::strtod(buf.c_str(), &end);
  if (end == buf.c_str()) {
    if (why) *why = fmt::format("'{}' is not a number (expected e.g. '2 mm' or 0.002)", text);
    return std::nullopt;
  }
  if (!std::isfinite(v)) {
    if (why) *why = fmt::format("'{}' is not a finite number", text);
    return std::nullopt;
  }
  auto u = parse_unit(std::string_view(end), why);
  if (!u) return std::nullopt;
  return Quantity{v * u->value, u->dimension};
}

}  // namespace pdlee
