/// \file
/// Physical quantities with units in deck strings ("23.47 mm", "8.96 g/cm^3", "383 J/(kg K)"):
/// parse to SI with a dimension check.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace ejecta::units {

/// Exponents of the SI base dimensions used here: length, mass, time, temperature.
struct Dimension {
  int L = 0, M = 0, T = 0, Theta = 0;
  friend bool operator==(const Dimension&, const Dimension&) = default;
  Dimension operator*(const Dimension& o) const {
    return {L + o.L, M + o.M, T + o.T, Theta + o.Theta};
  }
  Dimension operator/(const Dimension& o) const {
    return {L - o.L, M - o.M, T - o.T, Theta - o.Theta};
  }
  Dimension pow(int p) const { return {L * p, M * p, T * p, Theta * p}; }
};

namespace dim {
inline constexpr Dimension None{};
inline constexpr Dimension Length{1, 0, 0, 0};
inline constexpr Dimension Mass{0, 1, 0, 0};
inline constexpr Dimension Time{0, 0, 1, 0};
inline constexpr Dimension Temperature{0, 0, 0, 1};
inline constexpr Dimension Velocity{1, 0, -1, 0};
inline constexpr Dimension Acceleration{1, 0, -2, 0};
inline constexpr Dimension Density{-3, 1, 0, 0};
inline constexpr Dimension Pressure{-1, 1, -2, 0};
inline constexpr Dimension Energy{2, 1, -2, 0};
inline constexpr Dimension Force{1, 1, -2, 0};
inline constexpr Dimension Rate{0, 0, -1, 0};
inline constexpr Dimension SpecificHeat{2, 0, -2, -1};
}  // namespace dim

/// Human name of a dimension, e.g. "length (m)" or "pressure (Pa)".
std::string describe(const Dimension& d);

struct Quantity {
  double value = 0.0;  ///< SI
  Dimension dim;
};

/// Parses "<number> [unit expression]". Unit expressions use products (space, '*'), quotients
/// ('/'), parentheses and integer powers ('^2', '^-1'), with SI prefixes. On failure returns
/// nullopt and writes a reason into *error.
std::optional<Quantity> parseQuantity(std::string_view text, std::string* error);

/// Parses a unit expression alone ("g/cm^3") into its SI scale and dimension.
std::optional<Quantity> parseUnit(std::string_view text, std::string* error);

}  // namespace ejecta::units
