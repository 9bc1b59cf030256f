// Writes the particles as a VTK XML unstructured grid (.vtu) of vertex cells, one per sphere,
// with the per-particle fields ParaView needs for glyphs (radius) and colouring; with breakage
// also octahedral_stress [Pa], strength [Pa], generation and fragment (1 = a broken grain's piece).
// The file is written under a temporary name and renamed, so a reader never sees half a file.
#pragma once

#include <string>
#include <vector>

#include "dem/particle_store.h"

namespace demfe::dem::io {

// Extra scalar field per particle (e.g. coordination number), same order as the store.
struct ScalarField {
  std::string name;
  std::vector<double> values;
};

// Throws std::runtime_error naming the file when it cannot be written.
void write_particles_vtu(const std::string& path, const ParticleStore& particles,
                         const std::vector<ScalarField>& extra = {});

}  // namespace demfe::dem::io
