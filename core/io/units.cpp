/// \file
/// Unit expression parser: a small recursive-descent grammar over a fixed unit table.
#include "core/io/units.hpp"

#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace ejecta::units {
namespace {

struct UnitEntry {
  std::string_view symbol;
  double scale;
  Dimension dim;
  bool prefixable;
};

// Base and derived units accepted in decks. Temperatures are absolute (K) only: an offset
// scale such as degC cannot be multiplied into compound units.
constexpr std::array<UnitEntry, 17> kUnits{{
    {"m", 1.0, dim::Length, true},
    {"g", 1e-3, dim::Mass, true},
    {"s", 1.0, dim::Time, true},
    {"K", 1.0, dim::Temperature, false},
    {"N", 1.0, dim::Force, true},
    {"Pa", 1.0, dim::Pressure, true},
    {"bar", 1e5, dim::Pressure, true},
    {"J", 1.0, dim::Energy, true},
    {"W", 1.0, Dimension{2, 1, -3, 0}, true},
    {"Hz", 1.0, dim::Rate, true},
    {"rad", 1.0, dim::None, false},
    {"min", 60.0, dim::Time, false},
    {"h", 3600.0, dim::Time, false},
    {"t", 1000.0, dim::Mass, false},
    {"in", 0.0254, dim::Length, false},
    {"ft", 0.3048, dim::Length, false},
    {"lbf", 4.4482216152605, dim::Force, false},
}};

struct Prefix {
  std::string_view symbol;
  double scale;
};
constexpr std::array<Prefix, 8> kPrefixes{{{"G", 1e9},
                                           {"M", 1e6},
                                           {"k", 1e3},
                                           {"c", 1e-2},
                                           {"m", 1e-3},
                                           {"u", 1e-6},
                                           {"\xC2\xB5", 1e-6},  // micro sign
                                           {"n", 1e-9}}};

std::optional<Quantity> lookupSymbol(std::string_view sym) {
  for (const auto& u : kUnits)
    if (u.symbol == sym) return Quantity{u.scale, u.dim};
  for (const auto& p : kPrefixes) {
    if (sym.size() <= p.symbol.size() || sym.substr(0, p.symbol.size()) != p.symbol) continue;
    const std::string_view rest = sym.substr(p.symbol.size());
    for (const auto& u : kUnits)
      if (u.prefixable && u.symbol == rest) return Quantity{p.scale * u.scale, u.dim};
  }
  return std::nullopt;
}

class UnitParser {
 public:
  UnitParser(std::string_view s, std::string* err) : s_(s), err_(err) {}

  std::optional<Quantity> parseAll() {
    skipSpace();
    if (pos_ == s_.size()) return Quantity{1.0, dim::None};
    auto q = expression();
    if (!q) return q;
    skipSpace();
    if (pos_ != s_.size()) return fail("unexpected '" + std::string(s_.substr(pos_)) + "'");
    return q;
  }

 private:
  std::optional<Quantity> expression() {
    auto lhs = power();
    if (!lhs) return lhs;
    for (;;) {
      const std::size_t save = pos_;
      skipSpace();
      if (pos_ == s_.size() || s_[pos_] == ')') {
        pos_ = save;
        skipSpace();
        return lhs;
      }
      bool divide = false;
      if (s_[pos_] == '/') {
        divide = true;
        ++pos_;
      } else if (s_[pos_] == '*') {
        ++pos_;
      } else if (save == pos_) {
        return fail("expected '*', '/' or a space between units");
      }
      auto rhs = power();
      if (!rhs) return rhs;
      if (divide) {
        lhs->value /= rhs->value;
        lhs->dim = lhs->dim / rhs->dim;
      } else {
        lhs->value *= rhs->value;
        lhs->dim = lhs->dim * rhs->dim;
      }
    }
  }

  std::optional<Quantity> power() {
    auto base = primary();
    if (!base) return base;
    if (pos_ < s_.size() && s_[pos_] == '^') {
      ++pos_;
      const char* begin = s_.data() + pos_;
      char* end = nullptr;
      const long p = std::strtol(begin, &end, 10);
      if (end == begin) return fail("expected an integer exponent after '^'");
      pos_ += static_cast<std::size_t>(end - begin);
      base->value = std::pow(base->value, static_cast<double>(p));
      base->dim = base->dim.pow(static_cast<int>(p));
    }
    return base;
  }

  std::optional<Quantity> primary() {
    skipSpace();
    if (pos_ == s_.size()) return fail("unit expression ends early");
    if (s_[pos_] == '(') {
      ++pos_;
      auto inner = expression();
      if (!inner) return inner;
      skipSpace();
      if (pos_ == s_.size() || s_[pos_] != ')') return fail("missing ')'");
      ++pos_;
      return inner;
    }
    if (s_[pos_] == '1') {  // "1/s"
      ++pos_;
      return Quantity{1.0, dim::None};
    }
    const std::size_t start = pos_;
    while (pos_ < s_.size() && (std::isalpha(static_cast<unsigned char>(s_[pos_])) ||
                                static_cast<unsigned char>(s_[pos_]) >= 0x80))
      ++pos_;
    if (pos_ == start) return fail("expected a unit at '" + std::string(s_.substr(start)) + "'");
    const std::string_view sym = s_.substr(start, pos_ - start);
    auto q = lookupSymbol(sym);
    if (!q) {
      if (sym == "C" || sym == "degC") return fail("temperatures are absolute: write K");
      return fail("unknown unit '" + std::string(sym) + "'");
    }
    return q;
  }

  void skipSpace() {
    while (pos_ < s_.size() && s_[pos_] == ' ') ++pos_;
  }
  std::optional<Quantity> fail(const std::string& why) {
    if (err_) *err_ = why;
    return std::nullopt;
  }

  std::string_view s_;
  std::size_t pos_ = 0;
  std::string* err_;
};

}  // namespace

std::string describe(const Dimension& d) {
  struct Named {
    Dimension d;
    const char* name;
  };
  static const Named named[] = {{dim::None, "a dimensionless number"},
                                {dim::Length, "length (m)"},
                                {dim::Mass, "mass (kg)"},
                                {dim::Time, "time (s)"},
                                {dim::Temperature, "temperature (K)"},
                                {dim::Velocity, "velocity (m/s)"},
                                {dim::Acceleration, "acceleration (m/s^2)"},
                                {dim::Density, "density (kg/m^3)"},
                                {dim::Pressure, "pressure or stress (Pa)"},
                                {dim::Energy, "energy (J)"},
                                {dim::Force, "force (N)"},
                                {dim::Rate, "rate (1/s)"},
                                {dim::SpecificHeat, "specific heat (J/(kg K))"}};
  for (const auto& n : named)
    if (n.d == d) return n.name;
  std::ostringstream os;
  os << "m^" << d.L << " kg^" << d.M << " s^" << d.T << " K^" << d.Theta;
  return os.str();
}

std::optional<Quantity> parseUnit(std::string_view text, std::string* error) {
  const std::size_t first = text.find_first_not_of(' ');
  if (first != std::string_view::npos && text[first] == '/') {  // "1 /s": implicit numerator
    std::string with_one(1, '1');
    with_one.append(text.substr(first));
    return UnitParser(with_one, error).parseAll();
  }
  return UnitParser(text, error).parseAll();
}

std::optional<Quantity> parseQuantity(std::string_view text, std::string* error) {
  const std::string s(text);
  const char* begin = s.c_str();
  char* end = nullptr;
  const double number = std::strtod(begin, &end);
  if (end == begin) {
    if (error) *error = "expected a number followed by a unit, e.g. \"10 mm\"";
    return std::nullopt;
  }
  if (!std::isfinite(number)) {
    if (error) *error = "the number is not finite";
    return std::nullopt;
  }
  auto unit = parseUnit(std::string_view(s).substr(static_cast<std::size_t>(end - begin)), error);
  if (!unit) return std::nullopt;
  return Quantity{number * unit->value, unit->dim};
}

}  // namespace ejecta::units
