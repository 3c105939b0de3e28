// The edge where files come in and go out: catalogs, configurations and problems (YAML),
// plans (JSON). Every error is a Diagnostic `FILE:LINE:COL: message` naming the offending
// thing; nothing here throws, prints or exits.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "cellsat/arm.hpp"
#include "cellsat/catalog.hpp"
#include "cellsat/configuration.hpp"
#include "cellsat/plan.hpp"
#include "cellsat/problem.hpp"

namespace cellsat::io {

struct Diagnostic {
  std::string file;
  int line = 0;    // 1-based; 0 when the file could not be read at all
  int column = 0;  // 1-based
  std::string message;
  std::string to_string() const;  // "FILE:LINE:COL: message" (or "FILE: message")
};

// A value, or the first error that prevented it.
template <class T>
struct Loaded {
  std::optional<T> value;
  Diagnostic error;
  explicit operator bool() const { return value.has_value(); }
  T& operator*() { return *value; }
  const T& operator*() const { return *value; }
  T* operator->() { return &*value; }
  const T* operator->() const { return &*value; }
};

// What a file holds, read from its `format` key.
enum class FileKind { catalog, configuration, problem, plan };
std::string_view to_string(FileKind k);
Loaded<FileKind> detect_kind(const std::string& path);

// Loaders take a path; references inside a file ("catalog:", "initial:", "mesh:") are
// resolved relative to the directory of the file that names them. The parse_* variants
// take the text itself, `file` naming it in diagnostics and `base_dir` anchoring
// references.
Loaded<std::shared_ptr<const Catalog>> load_catalog(const std::string& path);
Loaded<Configuration> load_configuration(const std::string& path, bool initial = false);
Loaded<Problem> load_problem(const std::string& path);
Loaded<Problem> parse_problem(std::string_view text, const std::string& file, const std::string& base_dir);
Loaded<Configuration> parse_configuration(std::string_view text, const std::string& file,
                                          const std::string& base_dir, bool initial = false);
Loaded<std::shared_ptr<const Catalog>> parse_catalog(std::string_view text, const std::string& file,
                                                     const std::string& base_dir);

// Plans (DESIGN §5). Shape errors are reported as FILE:LINE:COL like any input error.
Loaded<Plan> load_plan(const std::string& path);
Loaded<Plan> parse_plan(std::string_view text, const std::string& file);
std::string plan_to_json(const Plan& plan);
// Writes atomically: a temporary file in the same directory, renamed over `path` only when
// complete, so a failure never leaves a partial file. Returns the error, if any.
std::optional<Diagnostic> write_plan(const std::string& path, const Plan& plan);
// The same for any text (summaries, exports); `what` names it in the error ("the summary").
std::optional<Diagnostic> write_text_atomically(const std::string& path, const std::string& text,
                                                const std::string& what);

// The assembling cell's parameters (data/arm/default.yaml), validated like every input.
Loaded<ArmModel> load_arm_model(const std::string& path);
Loaded<ArmModel> parse_arm_model(std::string_view text, const std::string& file);

}  // namespace cellsat::io
