// Checkpoint files: one HDF5 file (PETSc's viewer) written and read through the same calls, so
// one archive(Archive &) per module serves checkpoint and restart and the two cannot drift
// apart. Replicated values (every rank holds the same) are written by rank 0 and broadcast on
// reading; distributed fields are DMDA vectors (natural ordering: any rank count reads them) or
// per-rank blocks of rows in rank order (the particles). Every distributed dataset carries a
// checksum; reading checks that the file is HDF5, each dataset's size and checksum, that fields
// hold finite values, and fails with one line naming the dataset (kInputError).
#pragma once
#include <petscvec.h>
#include <petscviewer.h>

#include <memory>
#include <string>
#include <vector>

namespace lamina {

// HDF5's own error printing is off while one lives: Lamina reports a failed call once, in one
// line (HDF5 would print its whole stack on every rank).
class QuietHdf5 {
public:
  QuietHdf5();
  ~QuietHdf5();
  QuietHdf5(const QuietHdf5 &) = delete;
  QuietHdf5 &operator=(const QuietHdf5 &) = delete;

private:
  void *handler_ = nullptr, *data_ = nullptr;
};

class Archive {
public:
  Archive(const Archive &) = delete;
  Archive &operator=(const Archive &) = delete;
  ~Archive();
  // Opens path for writing (a checkpoint) or reading (a restart); collective.
  static PetscErrorCode open(MPI_Comm comm, const std::string &path, bool write, std::unique_ptr<Archive> *archive);
  PetscErrorCode close();
  bool reading() const { return !write_; }
  MPI_Comm comm() const { return comm_; }

  // Names are paths inside the file ("particles/counts/added").
  PetscErrorCode real(const std::string &name, PetscReal *value);
  // A count read from the file, checked to lie in [0, most] before anything is sized by it.
  PetscErrorCode count(const std::string &name, PetscInt *n, PetscInt most);
  PetscErrorCode integer(const std::string &name, PetscInt *value);
  PetscErrorCode integer(const std::string &name, PetscInt64 *value);
  PetscErrorCode flag(const std::string &name, bool *value);
  PetscErrorCode text(const std::string &name, std::string *value);
  // finite: reading checks every value is finite (series may hold NaN where a quantity is undefined).
  PetscErrorCode reals(const std::string &name, std::vector<double> *values, bool finite = false);
  PetscErrorCode integers(const std::string &name, std::vector<long> *values);
  // Rows of equal length (a spectrum per step).
  PetscErrorCode table(const std::string &name, std::vector<std::vector<double>> *rows);
  // A vector of a DMDA (VecView / VecLoad in natural ordering).
  PetscErrorCode vec(const std::string &name, Vec v);
  // This rank's block of a distributed array of rows of bs values, the blocks in rank order.
  // Reading: `rows` is the number of rows this rank takes (the blocks may be split differently
  // from the writer's).
  PetscErrorCode block(const std::string &name, PetscInt bs, PetscInt rows, std::vector<double> *data);
  // Whether `name` was written (a reader may meet files of older versions).
  PetscErrorCode has(const std::string &name, bool *present);

private:
  Archive() = default;
  PetscErrorCode scalar(const std::string &name, PetscDataType type, void *value);
  PetscErrorCode dataset(const std::string &name, PetscInt localSize, PetscInt bs, double *data, PetscInt globalSize, bool finite);
  PetscErrorCode requireStoredSize(const std::string &name, const std::string &leaf, PetscInt expected);
  PetscErrorCode guard(const std::string &name, Vec v);
  PetscErrorCode requireFinite(const std::string &name, Vec v);

  MPI_Comm comm_ = MPI_COMM_NULL;
  PetscViewer viewer_ = nullptr;
  bool write_ = true;
  PetscMPIInt rank_ = 0;
  std::unique_ptr<QuietHdf5> quiet_;  // while reading
  std::string path_;
  PetscErrorCode requireLength(const std::string &name, PetscInt n);
};

} // namespace lamina
