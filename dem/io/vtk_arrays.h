// VTK data arrays from the DEM's vectors (shared by the particle and bond writers), and the
// atomic write of an unstructured grid (temporary name, then rename).
#pragma once

#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkUnstructuredGrid.h>

#include <string>
#include <vector>

#include "dem/types.h"

namespace demfe::dem::io {

vtkNew<vtkDoubleArray> vector_array(const char* name, const std::vector<Vec3>& v);
vtkNew<vtkDoubleArray> scalar_array(const char* name, const std::vector<double>& v);
// Writes grid to path as binary, zlib-compressed .vtu; `what` names the file kind in errors.
void write_grid_atomically(vtkUnstructuredGrid* grid, const std::string& path, const std::string& what);

}  // namespace demfe::dem::io
