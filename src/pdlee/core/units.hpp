#pragma once
// Quantities with units: "2 mm", "70 m/s", "7 GPa", "400 us", "150 J/m^2". Everything inside is SI.
#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace pdlee {

// Exponents of (m, kg, s, rad). Angles carry their own dimension so that "30 deg" cannot be a length.
struct Dimension {
  std::array<int, 4> e{0, 0, 0, 0};
  friend bool operator==(const Dimension&, const Dimension&) = default;
  [[nodiscard]] std::string str() const;  // e.g. "kg m^-3"
};

namespace dim {
inline constexpr Dimension none{{0, 0, 0, 0}};
inline constexpr Dimension length{{1, 0, 0, 0}};
inline constexpr Dimension time{{0, 0, 1, 0}};
inline constexpr Dimension mass{{0, 1, 0, 0}};
inline constexpr Dimension velocity{{1, 0, -1, 0}};
inline constexpr Dimension density{{-3, 1, 0, 0}};
inline constexpr Dimension pressure{{-1, 1, -2, 0}};
inline constexpr Dimension force{{1, 1, -2, 0}};
inline constexpr Dimension energy{{2, 1, -2, 0}};
inline constexpr Dimension fracture_energy{{0, 1, -2, 0}};  // J/m^2 = kg s^-2
inline constexpr Dimension micromodulus{{-5, 1, -2, 0}};    // N/m^6 = kg m^-5 s^-2
inline constexpr Dimension angle{{0, 0, 0, 1}};
inline constexpr Dimension indenter_stiffness{{-4, 1, -2, 0}};  // force density per length^2: N/m^5
inline constexpr Dimension angular_velocity{{0, 0, -1, 1}};
}  // namespace dim

struct Quantity {
  double value = 0;  // SI
  Dimension dimension;
};

// Parses "<number> [unit expression]". Returns nullopt and fills `why` on failure.
std::optional<Quantity> parse_quantity(std::string_view text, std::string* why);
// Parses a unit expression alone ("kg/m^3", "J/m2", "m s^-1"): factor to SI and dimension.
std::optional<Quantity> parse_unit(std::string_view unit, std::string* why);

}  // namespace pdlee
