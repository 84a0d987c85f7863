#pragma once
// The viridis colour map as data (viridis_table.cpp): 256 sRGB triples in [0, 1], dark blue-violet
// (0.267, 0.005, 0.329) to yellow (0.993, 0.906, 0.144).
namespace pdlee {
extern const double kViridis[256][3];
}  // namespace pdlee
