#pragma once
#include "pdlee/pd/body.hpp"

namespace pdlee {
// Energy-based surface correction (Le & Bobaru 2018; peridynamics.md section 4): per particle and
// axis d, m_d = W_continuum / W_PD under a uniaxial strain along d; each bond's factor becomes
// g = [(n_x/m_x)^2 + (n_y/m_y)^2 + (n_z/m_z)^2]^(-1/2) with m_d averaged over the two ends.
// Multiplies bond_scale. Bulk points get g = 1/uniaxial_ratio, i.e. the continuum stiffness.
void apply_surface_correction(PdBody& b);
}  // namespace pdlee
