// Private helpers shared by the YAML readers of the io layer (catalogs, configurations,
// problems). Inside the io layer an input error is thrown as a ReadError; the public
// functions of io.hpp catch it (and yaml-cpp's and std exceptions) and return it as a
// Diagnostic. Nothing here prints or exits.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "cellsat/io.hpp"

namespace cellsat::io::detail {

// The one exception type of the io readers; never leaves a public function.
struct ReadError {
  Diagnostic diagnostic;
};

// A file being read: its name in diagnostics and the directory its references
// ("catalog:", "initial:", "mesh:") are resolved against ("" = the working directory).
struct Source {
  std::string file;
  std::string base_dir;
};

// FILE:LINE:COL from a 0-based yaml-cpp mark (a null mark gives line 0: "FILE: message").
Diagnostic diagnostic_at(const std::string& file, const YAML::Mark& mark, std::string message);
[[noreturn]] void fail(const Source& src, const YAML::Mark& mark, std::string message);
// "FILE: cannot read: <strerror>"
[[noreturn]] void fail_unreadable(const std::string& file, const std::string& error);

// ---- files and paths ----------------------------------------------------------------

// The whole file, or the strerror text of why it cannot be read (a directory gives
// "Is a directory").
struct FileText {
  std::optional<std::string> text;
  std::string error;
};
FileText read_file(const std::string& path);
// Whether the file opens and reads (at least its first byte); else the strerror text.
std::optional<std::string> unreadable(const std::string& path);
// `ref` anchored at `base_dir` (ref itself when absolute or when base_dir is empty).
std::string resolve(const std::string& base_dir, const std::string& ref);
// The directory a file's references are relative to ("" for a bare file name).
std::string directory_of(const std::string& path);
// Absolute and lexically normal, for messages; never throws.
std::string absolute_path(const std::string& path);
// Canonical (symlinks resolved) when the file exists, else absolute; never throws.
std::string canonical_path(const std::string& path);
// The file name without directory and extension ("dir/p.yaml" -> "p").
std::string stem_of(const std::string& path);

// ---- YAML documents -----------------------------------------------------------------

// Parses text that must hold exactly one YAML document; syntax errors become ReadErrors
// at yaml-cpp's mark. An empty file gives a Null node.
YAML::Node parse_document(std::string_view text, const Source& src);

// "'text'" for a scalar, "a mapping", "a sequence", "nothing" (null): for "found ..." texts.
std::string describe(const YAML::Node& node);

// ---- suggestions ----------------------------------------------------------------------

std::size_t edit_distance(std::string_view a, std::string_view b);
// The nearest candidate when it is close: a case-insensitive match, or an edit distance
// of at most 2 that is also smaller than the candidate's length (so that "xy" is not
// "close" to "at"). Ties go to the earliest candidate.
std::optional<std::string> nearest(std::string_view word, const std::vector<std::string>& candidates);
// "; did you mean 'x'?" or "".
std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates);
// "a, b, c"
std::string join(const std::vector<std::string>& words, std::string_view sep = ", ");

// ---- mappings -------------------------------------------------------------------------

// A YAML mapping read strictly: it must be a mapping, its keys must be scalars, no key
// may appear twice (yaml-cpp keeps duplicates silently; the second is reported, with the
// line of the first). `what` names the mapping in messages ("cell", "orientation", ...).
class MapReader {
 public:
  struct Entry {
    std::string name;
    YAML::Node key;
    YAML::Node value;
    YAML::Mark key_mark() const { return key.Mark(); }
    // The value's mark, or the key's when the value is null (yaml-cpp marks an empty
    // value at the next token, which may be on another line).
    YAML::Mark value_mark() const;
  };

  // `shape` completes "X must be a mapping" (e.g. "{z: DIR, x: DIR}"); `fallback` is
  // where to point when the node is null.
  MapReader(const Source& src, const YAML::Node& node, std::string what, const YAML::Mark& fallback,
            std::string_view shape = {});

  // Every key must be one of `known`; else "unknown key 'k' in WHAT; did you mean ...?".
  void check_keys(const std::vector<std::string>& known) const;

  const Entry* find(std::string_view key) const;
  // The entry, or "missing 'key' in WHAT" at the mapping (`hint` is appended).
  const Entry& require(std::string_view key, std::string_view hint = {}) const;

  const std::vector<Entry>& entries() const { return entries_; }
  const YAML::Mark& mark() const { return mark_; }
  const Source& source() const { return src_; }
  const std::string& what() const { return what_; }

 private:
  const Source& src_;
  std::string what_;
  YAML::Mark mark_;
  std::vector<Entry> entries_;
  std::unordered_map<std::string, std::size_t> index_;  // name -> entries_ position
};

// `format` must be `expected` and `version` the integer 1; when `required` is false
// (inline configurations) both may be absent, but are checked when present.
void check_header(const MapReader& map, std::string_view expected, bool required = true);

// ---- scalars --------------------------------------------------------------------------

// A scalar's text (quoted or plain); `what` names it in "WHAT must be a string".
std::string read_string(const Source& src, const MapReader::Entry& e, std::string_view what);
// A decimal integer scalar: [+-]?[0-9]+ (leading zeros are decimal), fitting int32.
std::int32_t read_int32(const Source& src, const YAML::Node& node, const YAML::Mark& mark,
                        std::string_view what);
// Parses the text alone; nullopt on bad syntax, *out_of_range set when it is too large.
std::optional<std::int32_t> parse_int32(std::string_view text, bool* out_of_range);
// One of +x -x +y -y +z -z.
Dir read_dir(const Source& src, const YAML::Node& node, const YAML::Mark& mark, std::string_view what);
// [x, y, z]
Vec3i read_position(const Source& src, const MapReader::Entry& e);
// {z: DIR, x: DIR} with x optional (the canonical in-face axis of z).
Rotation read_orientation(const Source& src, const MapReader::Entry& e);

// ---- catalogs -------------------------------------------------------------------------

// Catalogs already read while loading one top-level file, by canonical path, so that
// two configurations naming one catalog file share it.
using CatalogCache = std::map<std::string, std::shared_ptr<const Catalog>>;

// A catalog document (already parsed) of file src.file.
std::shared_ptr<const Catalog> read_catalog(const Source& src, const YAML::Node& root);
// The catalog a `catalog:` entry names: "default", or a path relative to src.base_dir.
// A file that cannot be read is reported at the entry's value.
std::shared_ptr<const Catalog> resolve_catalog(const Source& src, const MapReader::Entry& e,
                                               CatalogCache& cache);

// ---- configurations -------------------------------------------------------------------

// Where each part of a configuration was written, to point diagnostics at it.
struct CellMarks {
  YAML::Mark cell, type, at;
  std::optional<YAML::Mark> id, orientation;
};
struct SiteMarks {
  YAML::Mark site, cell, face;
};
struct ConfigMarks {
  std::string file;
  YAML::Mark root;
  YAML::Mark cells_key;
  std::vector<CellMarks> cells;  // by CellIndex (cells are added in file order)
  std::optional<std::array<SiteMarks, 2>> arm;
};

struct ConfigRead {
  Configuration config;
  ConfigMarks marks;
};

// Reads and validates a configuration mapping. `inline_in_problem`: format and version
// may be omitted and `inherited` (if any) is the catalog when the mapping names none.
// `what` names it in messages ("configuration", "initial configuration", ...).
ConfigRead read_configuration(const Source& src, const YAML::Node& root, bool initial,
                              bool inline_in_problem, const std::shared_ptr<const Catalog>& inherited,
                              CatalogCache& cache, const std::string& what);

// ---- the boundary ---------------------------------------------------------------------

// Runs `body`, turning every exception into the Loaded's Diagnostic (`file` names
// yaml-cpp and std exceptions that escaped without a position of their own).
template <class T, class F>
Loaded<T> guarded(const std::string& file, F&& body) {
  Loaded<T> out;
  try {
    out.value.emplace(body());
  } catch (const ReadError& e) {
    out.value.reset();
    out.error = e.diagnostic;
  } catch (const YAML::Exception& e) {
    out.value.reset();
    out.error = diagnostic_at(file, e.mark, e.msg);
  } catch (const std::exception& e) {
    out.value.reset();
    out.error = Diagnostic{file, 0, 0, std::string("internal error: ") + e.what()};
  } catch (...) {
    out.value.reset();
    out.error = Diagnostic{file, 0, 0, "internal error"};
  }
  return out;
}

}  // namespace cellsat::io::detail
