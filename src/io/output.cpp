#include "lamina/output.hpp"

#include <petscviewerhdf5.h>

#include <cstdio>
#include <sstream>
#include <sys/stat.h>

#include "lamina/log.hpp"
#include "lamina/summary.hpp"

namespace lamina {

PetscErrorCode OutputWriter::setup(MPI_Comm comm, const std::string &directory, const std::string &scene) {
  PetscMPIInt rank;
  PetscFunctionBeginUser;
  comm_ = comm;
  directory_ = directory.empty() ? "." : directory;
  scene_ = scene;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  int ok = 1;
  if (rank == 0) {
    // mkdir -p
    std::string partial;
    std::istringstream parts(directory_);
    std::string piece;
    if (!directory_.empty() && directory_[0] == '/') partial = "/";
    while (std::getline(parts, piece, '/')) {
      if (piece.empty()) continue;
      partial += piece + "/";
      mkdir(partial.c_str(), 0755);
    }
    struct stat st;
    ok = stat(directory_.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
  }
  PetscCallMPI(MPI_Bcast(&ok, 1, MPI_INT, 0, comm));
  PetscCheck(ok, comm, PETSC_ERR_USER_INPUT, "option -output_dir: cannot create directory '%s'",
             directory_.c_str());
  PetscFunctionReturn(0);
}

std::string OutputWriter::xdmfPath() const { return directory_ + "/" + scene_ + ".xdmf"; }

static PetscErrorCode viewNamed(PetscViewer viewer, Vec v, const char *name) {
  PetscFunctionBeginUser;
  PetscCall(PetscObjectSetName((PetscObject)v, name));
  PetscCall(VecView(v, viewer));
  PetscFunctionReturn(0);
}

PetscErrorCode OutputWriter::write(const StokesSystem &stokes, PetscInt step, PetscReal time,
                                   PetscReal shortening) {
  PetscMPIInt rank;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm_, &rank));
  const Mesh &mesh = stokes.mesh();
  char name[PETSC_MAX_PATH_LEN];
  PetscCall(PetscSNPrintf(name, sizeof name, "%s_%05" PetscInt_FMT ".h5", scene_.c_str(), step));
  const std::string path = directory_ + "/" + name, tmp = path + ".tmp";

  // Written under a temporary name and renamed when closed: a crash leaves no complete-looking file.
  PetscCall(PetscLogEventBegin(logEvents().output, 0, 0, 0, 0));
  PetscViewer viewer;
  PetscCall(PetscViewerHDF5Open(comm_, tmp.c_str(), FILE_MODE_WRITE, &viewer));
  PetscCall(PetscViewerHDF5PushGroup(viewer, "/mesh"));
  Vec coords;
  PetscCall(DMGetCoordinates(mesh.nodal(), &coords));
  PetscCall(viewNamed(viewer, coords, "coordinates"));
  PetscCall(PetscViewerHDF5PopGroup(viewer));

  PetscCall(PetscViewerHDF5PushGroup(viewer, "/fields"));
  Vec u, p;
  PetscCall(DMCompositeGetAccess(mesh.pack(), stokes.solution(), &u, &p));
  PetscCheck(mesh.nodalDofs() == 2, comm_, PETSC_ERR_SUP, "output of a rotation dof is not implemented");
  PetscCall(viewNamed(viewer, u, "velocity"));
  PetscCall(viewNamed(viewer, p, "pressure"));
  PetscCall(DMCompositeRestoreAccess(mesh.pack(), stokes.solution(), &u, &p));
  PetscCall(PetscViewerHDF5PopGroup(viewer));

  PetscCall(PetscViewerHDF5WriteAttribute(viewer, "/", "time", PETSC_REAL, &time));
  PetscCall(PetscViewerHDF5WriteAttribute(viewer, "/", "step", PETSC_INT, &step));
  PetscCall(PetscViewerHDF5WriteAttribute(viewer, "/", "shortening", PETSC_REAL, &shortening));
  PetscCall(PetscViewerDestroy(&viewer));
  int ok = 1;
  if (rank == 0) ok = std::rename(tmp.c_str(), path.c_str()) == 0;
  PetscCallMPI(MPI_Bcast(&ok, 1, MPI_INT, 0, comm_));
  PetscCheck(ok, comm_, PETSC_ERR_FILE_WRITE, "cannot rename %s", tmp.c_str());

  files_.push_back(name);
  times_.push_back(time);
  PetscCall(writeXdmf(mesh));
  PetscCall(PetscLogEventEnd(logEvents().output, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

// A temporal collection with one uniform 2DSMesh grid per step. ParaView 5.11 reads 2DSMesh with
// XY geometry; 2DCoRectMesh lands in the Y-Z plane (see doc/design.md).
PetscErrorCode OutputWriter::writeXdmf(const Mesh &mesh) const {
  PetscFunctionBeginUser;
  const PetscInt p = mesh.element().order();
  const long nx = p * mesh.mx() + 1, ny = p * mesh.my() + 1, mx = mesh.mx(), my = mesh.my();
  auto item = [](const std::string &dims, const std::string &file, const char *dataset) {
    return "<DataItem Dimensions=\"" + dims + "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" +
           file + ":" + dataset + "</DataItem>";
  };
  const std::string node = std::to_string(ny) + " " + std::to_string(nx);
  const std::string cell = std::to_string(my) + " " + std::to_string(mx);
  std::ostringstream os;
  os << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"2.0\">\n"
     << " <Domain>\n  <Grid Name=\"" << scene_ << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (size_t s = 0; s < files_.size(); ++s) {
    const std::string &f = files_[s];
    os << "   <Grid Name=\"mesh\" GridType=\"Uniform\">\n"
       << "    <Time Value=\"" << jsonNumber(times_[s]) << "\"/>\n"
       << "    <Topology TopologyType=\"2DSMesh\" Dimensions=\"" << node << "\"/>\n"
       << "    <Geometry GeometryType=\"XY\">" << item(node + " 2", f, "/mesh/coordinates") << "</Geometry>\n"
       << "    <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">"
       << item(node + " 2", f, "/fields/velocity") << "</Attribute>\n"
       << "    <Attribute Name=\"pressure\" AttributeType=\"Scalar\" Center=\"Cell\">"
       << item(cell, f, "/fields/pressure") << "</Attribute>\n"
       << "   </Grid>\n";
  }
  os << "  </Grid>\n </Domain>\n</Xdmf>\n";
  PetscCall(writeFileAtomically(comm_, xdmfPath(), os.str()));
  PetscFunctionReturn(0);
}

} // namespace lamina
