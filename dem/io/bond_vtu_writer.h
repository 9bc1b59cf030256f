// Writes the bonds as a VTK XML unstructured grid (.vtu) of line cells from grain centre to
// grain centre, for ParaView: intact bonds at the current positions, failed bonds where their
// grains were when they failed. Cell data: normal_force [N] (tension positive), shear_force
// [N], twist_moment and bending_moment [N m] (magnitudes), force (vector on the second grain,
// [N]), sigma_max and tau_max (rim stresses [Pa]; forces [N] for contact bonds),
// normal_strength and shear_strength, radius [m], intact (1/0), failure (0 intact, 1 tension,
// 2 shear, 3 grain breakage) and failure_time [s] (-1 while intact). Written atomically.
#pragma once

#include <string>

#include "dem/bonds.h"
#include "dem/particle_store.h"

namespace demfe::dem::io {

// Throws std::runtime_error naming the file when it cannot be written.
void write_bonds_vtu(const std::string& path, const ParticleStore& particles, const BondSet& bonds);

}  // namespace demfe::dem::io
