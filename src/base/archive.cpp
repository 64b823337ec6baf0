#include "lamina/archive.hpp"

#include <hdf5.h>
#include <petscdmda.h>
#include <petscviewerhdf5.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "lamina/fault.hpp"
#include "lamina/options.hpp"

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

std::uint64_t mix64(std::uint64_t x) {  // splitmix64's finaliser
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// A checksum of a distributed array as it lies in the file: the sum over entries of a hash of
// (position in the file, the value's bits). Sums commute, so any rank split gives the same one;
// the position makes moved values count.
PetscErrorCode checksum(MPI_Comm comm, const PetscScalar *a, PetscInt n, PetscInt first, std::string *hex) {
  PetscFunctionBeginUser;
  std::uint64_t local = 0, global = 0;
  for (PetscInt k = 0; k < n; ++k) {
    std::uint64_t bits;
    const double v = PetscRealPart(a[k]);
    std::memcpy(&bits, &v, sizeof bits);
    local += mix64(mix64((std::uint64_t)(first + k)) ^ bits);
  }
  PetscCallMPI(MPI_Allreduce(&local, &global, 1, MPI_UINT64_T, MPI_SUM, comm));
  char text[32];
  std::snprintf(text, sizeof text, "%016llx", (unsigned long long)global);
  *hex = text;
  PetscFunctionReturn(0);
}

std::uint64_t fnv1a(const unsigned char *bytes, size_t n) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (size_t k = 0; k < n; ++k) h = (h ^ bytes[k]) * 0x100000001b3ull;
  return h;
}

// The root attribute holding the digest of all the others.
const char kDigest[] = "archive.digest";

// Rank 0, on a closed file: the digest of every root attribute but the digest itself, its name
// and its bytes as stored (the dataset checksums are attributes too, so it covers the data). A
// sum, so the order of the attributes does not matter. False when the file cannot be read.
bool attributeDigest(hid_t root, std::string *hex) {
  struct State {
    std::uint64_t sum = 0;
    bool ok = true;
  } state;
  auto visit = [](hid_t loc, const char *name, const H5A_info_t *, void *data) -> herr_t {
    State &st = *(State *)data;
    if (std::strcmp(name, kDigest) == 0) return 0;
    const hid_t attr = H5Aopen(loc, name, H5P_DEFAULT);
    if (attr < 0) return st.ok = false, -1;
    const hid_t type = H5Aget_type(attr);
    std::vector<unsigned char> bytes(H5Aget_storage_size(attr));
    const bool read = type >= 0 && H5Tget_class(type) != H5T_VLEN && !(H5Tget_class(type) == H5T_STRING && H5Tis_variable_str(type) > 0) &&
                      H5Aread(attr, type, bytes.data()) >= 0;
    if (type >= 0) H5Tclose(type);
    H5Aclose(attr);
    if (!read) return st.ok = false, -1;
    st.sum += mix64(fnv1a((const unsigned char *)name, std::strlen(name)) ^ mix64(fnv1a(bytes.data(), bytes.size())));
    return 0;
  };
  hsize_t index = 0;
  if (H5Aiterate2(root, H5_INDEX_NAME, H5_ITER_NATIVE, &index, visit, &state) < 0 || !state.ok) return false;
  char text[32];
  std::snprintf(text, sizeof text, "%016llx", (unsigned long long)state.sum);
  *hex = text;
  return true;
}

// Rank 0 writes the digest into a closed checkpoint.
bool sealFile(const std::string &path) {
  QuietHdf5 quiet;
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (file < 0) return false;
  const hid_t root = H5Gopen2(file, "/", H5P_DEFAULT);
  std::string hex;
  bool ok = root >= 0 && attributeDigest(root, &hex);
  if (ok) {
    const hid_t type = H5Tcopy(H5T_C_S1), space = H5Screate(H5S_SCALAR);
    H5Tset_size(type, hex.size() + 1);
    const hid_t attr = H5Acreate2(root, kDigest, type, space, H5P_DEFAULT, H5P_DEFAULT);
    ok = attr >= 0 && H5Awrite(attr, type, hex.c_str()) >= 0;
    if (attr >= 0) H5Aclose(attr);
    H5Sclose(space);
    H5Tclose(type);
  }
  if (root >= 0) H5Gclose(root);
  return H5Fclose(file) >= 0 && ok;
}

// Rank 0: "" when the file's attributes match their digest, else what is wrong.
std::string digestProblem(const std::string &path) {
  QuietHdf5 quiet;
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) return "HDF5 cannot open it";
  const hid_t root = H5Gopen2(file, "/", H5P_DEFAULT);
  std::string problem, hex;
  if (root < 0 || !attributeDigest(root, &hex)) problem = "its attributes cannot be read";
  else if (H5Aexists(root, kDigest) <= 0) problem = "it carries no digest of its attributes (not written by this Lamina, or edited)";
  else {
    const hid_t attr = H5Aopen(root, kDigest, H5P_DEFAULT), type = attr >= 0 ? H5Aget_type(attr) : -1;
    char stored[64] = "";
    const bool fits = type >= 0 && H5Tget_class(type) == H5T_STRING && H5Tis_variable_str(type) <= 0 && H5Tget_size(type) < sizeof stored;
    if (!fits || H5Aread(attr, type, stored) < 0 || hex != stored) problem = "its attributes (the stored options, sizes, counts or dataset checksums) do not match their digest: edited or damaged";
    if (type >= 0) H5Tclose(type);
    if (attr >= 0) H5Aclose(attr);
  }
  if (root >= 0) H5Gclose(root);
  H5Fclose(file);
  return problem;
}

// Every rank: whether all values of every rank are finite.
PetscErrorCode allFinite(MPI_Comm comm, const PetscScalar *a, PetscInt n, bool *finite) {
  PetscFunctionBeginUser;
  int bad = 0;
  for (PetscInt k = 0; k < n && !bad; ++k) bad = !std::isfinite(PetscRealPart(a[k]));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &bad, 1, MPI_INT, MPI_MAX, comm));
  *finite = !bad;
  PetscFunctionReturn(0);
}

// Rank 0 opens the file alone, HDF5's own error printing off, before the collective open: a
// file that is not HDF5, truncated or damaged in its metadata is named in one line.
PetscErrorCode requireReadableHdf5(MPI_Comm comm, const std::string &path) {
  PetscFunctionBeginUser;
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  char problem[256] = "";
  if (rank == 0) {
    struct stat st;
    if (stat(path.c_str(), &st) != 0) std::snprintf(problem, sizeof problem, "it does not exist");
    else if (!S_ISREG(st.st_mode)) std::snprintf(problem, sizeof problem, "it is not a regular file");
    else if (st.st_size == 0) std::snprintf(problem, sizeof problem, "it is empty");
    else {
      QuietHdf5 quiet;
      if (H5Fis_hdf5(path.c_str()) <= 0) std::snprintf(problem, sizeof problem, "it is not an HDF5 file");
      else {
        const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
        if (f < 0) std::snprintf(problem, sizeof problem, "HDF5 cannot open it (truncated or damaged)");
        else H5Fclose(f);
      }
    }
  }
  if (rank == 0 && !problem[0]) std::snprintf(problem, sizeof problem, "%s", digestProblem(path).c_str());
  PetscCallMPI(MPI_Bcast(problem, sizeof problem, MPI_CHAR, 0, comm));
  PetscCheck(!problem[0], comm, kInputError, "option -restart: checkpoint '%s' cannot be read: %s", path.c_str(), problem);
  PetscFunctionReturn(0);
}
} // namespace

// Closing is collective (H5Fclose). An archive still open here is being unwound by an error that
// may have been raised on this rank alone: it is closed only if every rank comes to close it
// (else it is left open; the job is about to end).
Archive::~Archive() {
  if (viewer_ && everyRankArrives(comm_, failureAgreementSeconds())) PetscViewerDestroy(&viewer_);
}

QuietHdf5::QuietHdf5() {
  H5E_auto2_t handler;
  H5Eget_auto2(H5E_DEFAULT, &handler, &data_);
  handler_ = (void *)handler;
  H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
}

QuietHdf5::~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, (H5E_auto2_t)handler_, data_); }

PetscErrorCode Archive::open(MPI_Comm comm, const std::string &path, bool write, std::unique_ptr<Archive> *archive) {
  PetscFunctionBeginUser;
  std::unique_ptr<Archive> a(new Archive);
  a->comm_ = comm;
  a->write_ = write;
  a->path_ = path;
  PetscCallMPI(MPI_Comm_rank(comm, &a->rank_));
  if (!write) PetscCall(requireReadableHdf5(comm, path));
  if (!write) a->quiet_ = std::make_unique<QuietHdf5>();  // a damaged file is reported once, naming the dataset
  PetscCall(PetscViewerHDF5Open(comm, path.c_str(), write ? FILE_MODE_WRITE : FILE_MODE_READ, &a->viewer_));
  *archive = std::move(a);
  PetscFunctionReturn(0);
}

PetscErrorCode Archive::close() {
  PetscFunctionBeginUser;
  PetscCall(PetscViewerDestroy(&viewer_));
  quiet_.reset();
  if (write_) {  // the digest of every attribute, which reading requires
    int ok = 1;
    if (rank_ == 0) ok = sealFile(path_);
    PetscCallMPI(MPI_Bcast(&ok, 1, MPI_INT, 0, comm_));
    PetscCheck(ok, comm_, PETSC_ERR_FILE_WRITE, "cannot write the digest of %s", path_.c_str());
  }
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
PetscErrorCode Archive::dataset(const std::string &name, PetscInt localSize, PetscInt bs, double *data, PetscInt globalSize, bool finite) {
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
    PetscCall(requireStoredSize(name, leaf, globalSize));
    PetscCall(VecLoad(v, viewer_));
    PetscCall(VecGetArray(v, &a));
    for (PetscInt k = 0; k < localSize; ++k) data[k] = PetscRealPart(a[k]);
    PetscCall(VecRestoreArray(v, &a));
  }
  PetscCall(PetscViewerHDF5PopGroup(viewer_));
  PetscCall(guard(name, v));
  if (!write_ && finite) PetscCall(requireFinite(name, v));
  PetscCall(VecDestroy(&v));
  PetscFunctionReturn(0);
}

// Inside the dataset's group: the file holds `expected` values under `leaf`.
PetscErrorCode Archive::requireStoredSize(const std::string &name, const std::string &leaf, PetscInt expected) {
  PetscFunctionBeginUser;
  PetscBool has;
  PetscCall(PetscViewerHDF5HasDataset(viewer_, leaf.c_str(), &has));
  PetscCheck(has, comm_, kInputError, "checkpoint: dataset '%s' is missing", name.c_str());
  // The product of the dataset's dimensions ([ny][nx][dof] for a DMDA vector).
  hid_t file;
  PetscCall(PetscViewerHDF5GetFileId(viewer_, &file));
  const std::string path = "/" + name;
  double n = -1;
  const hid_t set = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  if (set >= 0) {
    const hid_t space = H5Dget_space(set);
    hsize_t dims[8];
    const int rank = space >= 0 ? H5Sget_simple_extent_ndims(space) : -1;
    if (rank >= 0 && rank <= 8 && H5Sget_simple_extent_dims(space, dims, NULL) == rank) {
      n = 1;
      for (int d = 0; d < rank; ++d) n *= (double)dims[d];
    }
    if (space >= 0) H5Sclose(space);
    H5Dclose(set);
  }
  PetscCheck(n == (double)expected, comm_, kInputError, "checkpoint: dataset '%s' holds %.0f values, %" PetscInt_FMT " expected", name.c_str(), n, expected);
  PetscFunctionReturn(0);
}

// The checksum of v as it lies in the file (natural ordering for a DMDA vector): written beside
// the dataset, compared on reading, so flipped bytes are found.
PetscErrorCode Archive::guard(const std::string &name, Vec v) {
  PetscFunctionBeginUser;
  DM dm = nullptr;
  PetscCall(VecGetDM(v, &dm));
  PetscBool isDa = PETSC_FALSE;
  if (dm) PetscCall(PetscObjectTypeCompare((PetscObject)dm, DMDA, &isDa));
  Vec inFile = v;
  if (isDa) {
    PetscCall(DMDACreateNaturalVector(dm, &inFile));
    PetscCall(DMDAGlobalToNaturalBegin(dm, v, INSERT_VALUES, inFile));
    PetscCall(DMDAGlobalToNaturalEnd(dm, v, INSERT_VALUES, inFile));
  }
  PetscInt first, n;
  PetscCall(VecGetOwnershipRange(inFile, &first, NULL));
  PetscCall(VecGetLocalSize(inFile, &n));
  const PetscScalar *a;
  PetscCall(VecGetArrayRead(inFile, &a));
  std::string sum;
  PetscCall(checksum(comm_, a, n, first, &sum));
  PetscCall(VecRestoreArrayRead(inFile, &a));
  if (isDa) PetscCall(VecDestroy(&inFile));
  const std::string attr = name + "/checksum";
  if (write_) PetscCall(text(attr, &sum));
  else {
    bool present;
    PetscCall(has(attr, &present));
    PetscCheck(present, comm_, kInputError, "checkpoint: dataset '%s' has no checksum", name.c_str());
    std::string stored;
    PetscCall(text(attr, &stored));
    PetscCheck(stored == sum, comm_, kInputError, "checkpoint: dataset '%s' is damaged (its checksum does not match)", name.c_str());
  }
  PetscFunctionReturn(0);
}

PetscErrorCode Archive::requireFinite(const std::string &name, Vec v) {
  PetscFunctionBeginUser;
  PetscInt n;
  const PetscScalar *a;
  PetscCall(VecGetLocalSize(v, &n));
  PetscCall(VecGetArrayRead(v, &a));
  bool finite;
  PetscCall(allFinite(comm_, a, n, &finite));
  PetscCall(VecRestoreArrayRead(v, &a));
  PetscCheck(finite, comm_, kInputError, "checkpoint: dataset '%s' holds a value that is not finite", name.c_str());
  PetscFunctionReturn(0);
}

PetscErrorCode Archive::count(const std::string &name, PetscInt *n, PetscInt most) {
  PetscFunctionBeginUser;
  PetscCall(integer(name, n));
  PetscCheck(write_ || (*n >= 0 && *n <= most), comm_, kInputError, "checkpoint: '%s' is %" PetscInt_FMT ", outside [0, %" PetscInt_FMT "]", name.c_str(), *n, most);
  PetscFunctionReturn(0);
}

// Reading: the file holds n values under name (a length read from the file is checked against
// the dataset itself before anything is allocated).
PetscErrorCode Archive::requireLength(const std::string &name, PetscInt n) {
  PetscFunctionBeginUser;
  PetscCheck(n >= 0, comm_, kInputError, "checkpoint: '%s/length' is %" PetscInt_FMT ", negative", name.c_str(), n);
  if (n == 0) PetscFunctionReturn(0);
  std::string group, leaf;
  splitPath(name, &group, &leaf);
  PetscCall(PetscViewerHDF5PushGroup(viewer_, group.c_str()));
  PetscCall(requireStoredSize(name, leaf, n));
  PetscCall(PetscViewerHDF5PopGroup(viewer_));
  PetscFunctionReturn(0);
}

PetscErrorCode Archive::reals(const std::string &name, std::vector<double> *values, bool finite) {
  PetscFunctionBeginUser;
  PetscInt n = (PetscInt)values->size();
  PetscCall(integer(name + "/length", &n));
  if (!write_) PetscCall(requireLength(name, n));
  if (!write_) values->assign(n, 0.0);
  // Rank 0 holds the whole array in the dataset; the others take it by broadcast.
  PetscCall(dataset(name, rank_ == 0 ? n : 0, 1, values->data(), n, finite));
  if (!write_ && n > 0) PetscCallMPI(MPI_Bcast(values->data(), (int)n, MPI_DOUBLE, 0, comm_));
  PetscFunctionReturn(0);
}

PetscErrorCode Archive::integers(const std::string &name, std::vector<long> *values) {
  PetscFunctionBeginUser;
  std::vector<double> v(values->begin(), values->end());
  PetscCall(reals(name, &v, true));
  for (double x : v)
    PetscCheck(x == std::floor(x) && std::fabs(x) < 9.0e15, comm_, kInputError, "checkpoint: dataset '%s' holds %g, not an integer", name.c_str(), x);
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
  if (!write_) {  // the width read from the file must cut the stored values into whole rows
    PetscInt n = 0;
    PetscCall(integer(name + "/length", &n));
    PetscCall(requireLength(name, n));
    PetscCheck(n == 0 || (width > 0 && n % width == 0), comm_, kInputError, "checkpoint: '%s/width' is %" PetscInt_FMT ", which does not divide its %" PetscInt_FMT " values",
               name.c_str(), width, n);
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
  else {
    PetscInt n;
    PetscCall(VecGetSize(v, &n));
    PetscCall(requireStoredSize(name, leaf, n));
    PetscCall(VecLoad(v, viewer_));
    PetscCall(requireFinite(name, v));
  }
  PetscCall(PetscViewerHDF5PopGroup(viewer_));
  PetscCall(guard(name, v));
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
  PetscCall(dataset(name, local * bs, bs, data->data(), total * bs, true));
  PetscFunctionReturn(0);
}

} // namespace lamina
