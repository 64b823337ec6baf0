// Per-step HDF5 files and a temporal XDMF collection that ParaView opens.
#pragma once
#include <string>
#include <vector>

#include "lamina/stokes.hpp"

namespace lamina {

class OutputWriter {
public:
  PetscErrorCode setup(MPI_Comm comm, const std::string &directory, const std::string &scene);
  // Writes DIR/<scene>_<step>.h5 and rewrites DIR/<scene>.xdmf to list every step so far.
  PetscErrorCode write(const StokesSystem &stokes, PetscInt step, PetscReal time,
                       PetscReal shortening);
  const std::string &directory() const { return directory_; }
  std::string xdmfPath() const;
  const std::vector<std::string> &files() const { return files_; }

private:
  PetscErrorCode writeXdmf(const Mesh &mesh) const;

  MPI_Comm comm_ = MPI_COMM_NULL;
  std::string directory_, scene_;
  std::vector<std::string> files_;  // h5 file names (relative to directory)
  std::vector<double> times_;
};

} // namespace lamina
