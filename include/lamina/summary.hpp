// The run summary (-summary FILE.json): one JSON object that scripts and tests read.
#pragma once
#include <petscsys.h>

#include <map>
#include <string>
#include <vector>

namespace lamina {

// An ordered JSON object; values are stored already rendered.
class JsonObject {
public:
  void set(const std::string &key, double value);
  void set(const std::string &key, long value);
  void set(const std::string &key, int value) { set(key, static_cast<long>(value)); }
  void set(const std::string &key, const std::string &value);
  void set(const std::string &key, const char *value) { set(key, std::string(value)); }
  void set(const std::string &key, const std::vector<double> &values);
  void set(const std::string &key, const std::vector<long> &values);
  void set(const std::string &key, const JsonObject &object);
  std::string render(int indent = 0) const;

private:
  void put(const std::string &key, const std::string &rendered);
  std::vector<std::pair<std::string, std::string>> entries_;
};

std::string jsonNumber(double value);

// Writes text to path atomically (temporary file + rename) from rank 0.
PetscErrorCode writeFileAtomically(MPI_Comm comm, const std::string &path, const std::string &text);
// mkdir -p on rank 0; every rank learns whether the directory exists (else one line naming option).
PetscErrorCode makeDirectories(MPI_Comm comm, const std::string &dir, const char *option);

} // namespace lamina
