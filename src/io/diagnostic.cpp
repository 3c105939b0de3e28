#include "cellsat/io.hpp"

namespace cellsat::io {

std::string Diagnostic::to_string() const {
  if (line <= 0) return file.empty() ? message : file + ": " + message;
  return file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + message;
}

std::string_view to_string(FileKind k) {
  switch (k) {
    case FileKind::catalog: return "catalog";
    case FileKind::configuration: return "configuration";
    case FileKind::problem: return "problem";
    case FileKind::plan: return "plan";
  }
  return "unknown";
}

}  // namespace cellsat::io
