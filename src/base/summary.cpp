#include "lamina/summary.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <sstream>

#include <cmath>
#include <cstdio>
#include <sstream>

namespace lamina {

std::string jsonNumber(double value) {
  if (!std::isfinite(value)) return "null";  // JSON has no NaN: a reader sees a missing value
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", value);
  return buf;
}

static std::string jsonString(const std::string &s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

void JsonObject::put(const std::string &key, const std::string &rendered) {
  for (auto &e : entries_)
    if (e.first == key) {
      e.second = rendered;
      return;
    }
  entries_.emplace_back(key, rendered);
}

void JsonObject::set(const std::string &key, double value) { put(key, jsonNumber(value)); }
void JsonObject::set(const std::string &key, long value) { put(key, std::to_string(value)); }
void JsonObject::set(const std::string &key, const std::string &value) { put(key, jsonString(value)); }
void JsonObject::set(const std::string &key, const std::vector<double> &values) {
  std::string s = "[";
  for (size_t i = 0; i < values.size(); ++i) s += (i ? ", " : "") + jsonNumber(values[i]);
  put(key, s + "]");
}
void JsonObject::set(const std::string &key, const std::vector<long> &values) {
  std::string s = "[";
  for (size_t i = 0; i < values.size(); ++i) s += (i ? ", " : "") + std::to_string(values[i]);
  put(key, s + "]");
}
void JsonObject::set(const std::string &key, const JsonObject &object) { put(key, object.render(1)); }

std::string JsonObject::render(int indent) const {
  const std::string pad(2 * (indent + 1), ' '), close(2 * indent, ' ');
  std::ostringstream os;
  os << "{";
  for (size_t i = 0; i < entries_.size(); ++i)
    os << (i ? "," : "") << "\n" << pad << jsonString(entries_[i].first) << ": " << entries_[i].second;
  os << "\n" << close << "}";
  return os.str();
}

PetscErrorCode writeFileAtomically(MPI_Comm comm, const std::string &path, const std::string &text) {
  PetscMPIInt rank;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  int ok = 1;
  if (rank == 0) {
    // Created exclusively: a '.tmp' that is not this write's (another program's file, a FIFO)
    // is never truncated or removed.
    const std::string tmp = path + ".tmp";
    const int fd = open(tmp.c_str(), O_CREAT | O_EXCL | O_WRONLY, 0644);
    FILE *f = fd >= 0 ? fdopen(fd, "w") : nullptr;
    ok = f != nullptr;
    if (f) {
      ok = std::fputs(text.c_str(), f) >= 0;
      ok = (std::fclose(f) == 0) && ok;
      ok = ok && std::rename(tmp.c_str(), path.c_str()) == 0;
      if (!ok) std::remove(tmp.c_str());
    } else if (fd >= 0) {
      close(fd);
      std::remove(tmp.c_str());
    }
  }
  PetscCallMPI(MPI_Bcast(&ok, 1, MPI_INT, 0, comm));
  PetscCheck(ok, comm, PETSC_ERR_FILE_WRITE, "cannot write %s (disk full, or no permission)", path.c_str());
  PetscFunctionReturn(0);
}

PetscErrorCode makeDirectories(MPI_Comm comm, const std::string &dir, const char *option) {
  PetscFunctionBeginUser;
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  int ok = 1;
  if (rank == 0) {
    std::string partial = !dir.empty() && dir[0] == '/' ? "/" : "";
    std::istringstream parts(dir);
    for (std::string piece; std::getline(parts, piece, '/');)
      if (!piece.empty()) partial += piece + "/", mkdir(partial.c_str(), 0755);
    struct stat st;
    ok = stat(dir.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
  }
  PetscCallMPI(MPI_Bcast(&ok, 1, MPI_INT, 0, comm));
  PetscCheck(ok, comm, PETSC_ERR_USER_INPUT, "option %s: cannot create directory '%s'", option, dir.c_str());
  PetscFunctionReturn(0);
}

} // namespace lamina
