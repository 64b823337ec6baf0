#include "lamina/archive.hpp"

#include <petscviewerhdf5.h>

#include <algorithm>

#include "lamina/fault.hpp"

namespace lamina {

namespace {
// Scalars and array lengths are attributes of the root group; '/' is not allowed in their names.
std::string attributeName(const std::string &name) {
  std::string a = name;
  std::replace(a.begin(), a.end(), '/', '.');
  return a;
}
void splitPath(const std::string &name, std::string *group, std::string *leaf) {
  const size_t slash = name.rfind('/');
  *group = slash == std::string::npos ? "/" : "/" + name.substr(0, slash);
  *leaf = slash == std::string::npos ? name : name.substr(slash + 1);
}
} // namespace

// Closing is collective (H5Fclose). An archive still open here is being unwound by an error that
// may have been raised on this rank alone: it is closed only if every rank comes to close it
// (else it is left open; the job is about to end).
Archive::~Archive() {
  if (viewer_ && everyRankArrives(comm_, kFailureAgreementSeconds)) PetscViewerDestroy(&viewer_);
}

PetscErrorCode Archive::open(MPI_Comm comm, const std::string &path, bool write, std::unique_ptr<Archive> *archive) {
  PetscFunctionBeginUser;
  std::unique_ptr<Archive> a(new Archive);
  a->comm_ = comm;
  a->write_ = write;
  PetscCallMPI(MPI_Comm_rank(comm, &a->rank_));
  PetscCall(PetscViewerHDF5Open(comm, path.c_str(), write ? FILE_MODE_WRITE : FILE_MODE_READ, &a->viewer_));
  *archive = std::move(a);
  PetscFunctionReturn(0);
}

PetscErrorCode Archive::close() {
  PetscFunctionBeginUser;
  PetscCall(PetscViewerDestroy(&viewer_));
  PetscFunctionReturn(0);
}

PetscErrorCode Archive::scalar(const std::string &name, PetscDataType type, void *value) {
  PetscFunctionBeginUser;
  const std::string attr = attributeName(name);
  if (write_) PetscCall(PetscViewerHDF5WriteAttribute(viewer_, "/", attr.c_str(), type, value));
  else {
    PetscBool has;
    PetscCall(PetscViewerHDF5HasAttribute(viewer_, "/", attr.c_str(), &has));
    PetscCheck(has, comm_, PETSC_ERR_FILE_UNEXPECTED, "checkpoint: '%s' is missing (not a Lamina checkpoint, or an incompatible one)", name.c_str());
    PetscCall(PetscViewerHDF5ReadAttribute(viewer_, "/", attr.c_str(), type, NULL, value));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode Archive::real(const std::string &name, PetscReal *value) { return scalar(name, PETSC_REAL, value); }

PetscErrorCode Archive::integer(const std::string &name, PetscInt *value) { return scalar(name, PETSC_INT, value); }

PetscErrorCode Archive::integer(const std::string &name, PetscInt64 *value) {
  PetscFunctionBeginUser;
  PetscReal v = (PetscReal)*value;  // exact below 2^53
  PetscCall(scalar(name, PETSC_REAL, &v));
  *value = (PetscInt64)v;
  PetscFunctionReturn(0);
}

PetscErrorCode Archive::flag(const std::string &name, bool *value) {
  PetscFunctionBeginUser;
  PetscInt v = *value ? 1 : 0;
  PetscCall(scalar(name, PETSC_INT, &v));
  *value = v != 0;
  PetscFunctionReturn(0);
}

PetscErrorCode Archive::text(const std::string &name, std::string *value) {
  PetscFunctionBeginUser;
  if (write_) {
    PetscCall(scalar(name, PETSC_STRING, (void *)value->c_str()));
  } else {
    char *s = nullptr;
    PetscCall(scalar(name, PETSC_STRING, &s));
    *value = s ? s : "";
    PetscCall(PetscFree(s));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode Archive::has(const std::string &name, bool *present) {
  PetscFunctionBeginUser;
  PetscBool a, l;
  PetscCall(PetscViewerHDF5HasAttribute(viewer_, "/", attributeName(name).c_str(), &a));
  PetscCall(PetscViewerHDF5HasAttribute(viewer_, "/", attributeName(name + "/length").c_str(), &l));
  *present = a || l;
  PetscFunctionReturn(0);
}

// One dataset of globalSize values (this rank's localSize of them), written or read in place.
PetscErrorCode Archive::dataset(const std::string &name, PetscInt localSize, PetscInt bs, double *data, PetscInt globalSize) {
  PetscFunctionBeginUser;
  if (globalSize == 0) PetscFunctionReturn(0);  // HDF5 datasets cannot be empty: the length says it
  std::string group, leaf;
  splitPath(name, &group, &leaf);
  Vec v;
  PetscCall(VecCreateMPI(comm_, localSize, globalSize, &v));
  PetscCall(VecSetBlockSize(v, bs));
  PetscCall(PetscObjectSetName((PetscObject)v, leaf.c_str()));
  PetscCall(PetscViewerHDF5PushGroup(viewer_, group.c_str()));
  PetscScalar *a;
  if (write_) {
    PetscCall(VecGetArray(v, &a));
    for (PetscInt k = 0; k < localSize; ++k) a[k] = data[k];
    PetscCall(VecRestoreArray(v, &a));
    PetscCall(VecView(v, viewer_));
  } else {
    PetscCall(VecLoad(v, viewer_));
    PetscCall(VecGetArray(v, &a));
    for (PetscInt k = 0; k < localSize; ++k) data[k] = PetscRealPart(a[k]);
    PetscCall(VecRestoreArray(v, &a));
  }
  PetscCall(PetscViewerHDF5PopGroup(viewer_));
  PetscCall(VecDestroy(&v));
  PetscFunctionReturn(0);
}

PetscErrorCode Archive::reals(const std::string &name, std::vector<double> *values) {
  PetscFunctionBeginUser;
  PetscInt n = (PetscInt)values->size();
  PetscCall(integer(name + "/length", &n));
  if (!write_) values->assign(n, 0.0);
  // Rank 0 holds the whole array in the dataset; the others take it by broadcast.
  PetscCall(dataset(name, rank_ == 0 ? n : 0, 1, values->data(), n));
  if (!write_ && n > 0) PetscCallMPI(MPI_Bcast(values->data(), (int)n, MPI_DOUBLE, 0, comm_));
  PetscFunctionReturn(0);
}

PetscErrorCode Archive::integers(const std::string &name, std::vector<long> *values) {
  PetscFunctionBeginUser;
  std::vector<double> v(values->begin(), values->end());
  PetscCall(reals(name, &v));
  values->assign(v.begin(), v.end());
  PetscFunctionReturn(0);
}

PetscErrorCode Archive::table(const std::string &name, std::vector<std::vector<double>> *rows) {
  PetscFunctionBeginUser;
  PetscInt width = rows->empty() ? 0 : (PetscInt)rows->front().size();
  PetscCall(integer(name + "/width", &width));
  std::vector<double> flat;
  for (const auto &r : *rows) {
    PetscCheck((PetscInt)r.size() == width, comm_, PETSC_ERR_ARG_SIZ, "checkpoint: rows of '%s' differ in length", name.c_str());
    flat.insert(flat.end(), r.begin(), r.end());
  }
  PetscCall(reals(name, &flat));
  if (!write_) {
    rows->clear();
    for (size_t k = 0; width > 0 && k < flat.size(); k += width) rows->emplace_back(flat.begin() + k, flat.begin() + k + width);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode Archive::vec(const std::string &name, Vec v) {
  PetscFunctionBeginUser;
  std::string group, leaf;
  splitPath(name, &group, &leaf);
  const char *old;
  PetscCall(PetscObjectGetName((PetscObject)v, &old));
  const std::string keep = old ? old : "";
  PetscCall(PetscObjectSetName((PetscObject)v, leaf.c_str()));
  PetscCall(PetscViewerHDF5PushGroup(viewer_, group.c_str()));
  if (write_) PetscCall(VecView(v, viewer_));
  else PetscCall(VecLoad(v, viewer_));
  PetscCall(PetscViewerHDF5PopGroup(viewer_));
  PetscCall(PetscObjectSetName((PetscObject)v, keep.c_str()));
  PetscFunctionReturn(0);
}

PetscErrorCode Archive::block(const std::string &name, PetscInt bs, PetscInt rows, std::vector<double> *data) {
  PetscFunctionBeginUser;
  PetscInt local = write_ ? (PetscInt)data->size() / bs : rows, total;
  PetscCallMPI(MPI_Allreduce(&local, &total, 1, MPIU_INT, MPI_SUM, comm_));
  PetscInt stored = total;
  PetscCall(integer(name + "/length", &stored));
  PetscCheck(stored == total, comm_, PETSC_ERR_FILE_UNEXPECTED, "checkpoint: '%s' holds %" PetscInt_FMT " rows, %" PetscInt_FMT " requested",
             name.c_str(), stored, total);
  if (!write_) data->assign(rows * bs, 0.0);
  PetscCall(dataset(name, local * bs, bs, data->data(), total * bs));
  PetscFunctionReturn(0);
}

} // namespace lamina
