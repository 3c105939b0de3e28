// Problem files (DESIGN §3): format, version, name, description, catalog, initial,
// expected, placement.
#include "yaml_reader.hpp"

namespace cellsat::io {

namespace detail {

namespace {

// One side of a problem: a configuration file named by a path, or an inline mapping.
ConfigRead read_side(const Source& src, const MapReader::Entry& e, bool initial,
                     const std::shared_ptr<const Catalog>& problem_catalog, CatalogCache& cache) {
  const std::string what = initial ? "initial configuration" : "expected configuration";
  const YAML::Node& v = e.value;
  if (v.IsMap()) return read_configuration(src, v, initial, true, problem_catalog, cache, what);
  if (!v.IsScalar())
    fail(src, e.value_mark(),
         "'" + e.name + "' must be the path of a configuration file or an inline configuration mapping, found " +
             describe(v));
  const std::string ref = v.Scalar();
  if (ref.empty()) fail(src, e.value_mark(), "'" + e.name + "' must be a path, found an empty string");
  const std::string path = resolve(src.base_dir, ref);
  const FileText f = read_file(path);
  if (!f.text)
    fail(src, e.value_mark(), "cannot read " + what + " '" + ref + "' (" + absolute_path(path) + "): " + f.error);
  const Source inner{path, directory_of(path)};
  return read_configuration(inner, parse_document(*f.text, inner), initial, false, nullptr, cache, "configuration");
}

Problem read_problem(const Source& src, const YAML::Node& root) {
  try {
    const MapReader top(src, root, "problem file", YAML::Mark(), "with 'format: cellsat-problem'");
    check_header(top, "cellsat-problem");
    top.check_keys({"format", "version", "name", "description", "catalog", "initial", "expected", "placement"});

    Problem p;
    if (const MapReader::Entry* e = top.find("name")) p.name = read_string(src, *e, "'name'");
    if (const MapReader::Entry* e = top.find("description")) read_string(src, *e, "'description'");

    CatalogCache cache;
    std::shared_ptr<const Catalog> catalog;  // for inline configurations that name none
    if (const MapReader::Entry* e = top.find("catalog")) catalog = resolve_catalog(src, *e, cache);

    const MapReader::Entry& initial =
        top.require("initial", "(the path of a configuration file, or an inline configuration)");
    const MapReader::Entry& expected =
        top.require("expected", "(the path of a configuration file, or an inline configuration)");

    PlacementMode placement = PlacementMode::free;
    if (const MapReader::Entry* e = top.find("placement")) {
      const bool scalar = e->value.IsScalar();
      const std::string text = scalar ? e->value.Scalar() : std::string();
      if (scalar && text == "free") {
        placement = PlacementMode::free;
      } else if (scalar && text == "fixed") {
        placement = PlacementMode::fixed;
      } else {
        fail(src, e->value_mark(),
             "'placement' must be 'free' or 'fixed', found " + describe(e->value) +
                 (scalar ? did_you_mean(text, {"free", "fixed"}) : std::string()));
      }
    }

    ConfigRead in = read_side(src, initial, true, catalog, cache);
    ConfigRead out = read_side(src, expected, false, catalog, cache);

    p.initial = std::move(in.config);
    p.expected = std::move(out.config);
    p.expected.arm.reset();  // validated above, but only the initial arm sites mean anything
    p.placement = placement;
    if (p.name.empty()) p.name = stem_of(src.file);

    if (std::optional<ProblemDefect> d = validate(p)) {
      using K = ProblemDefect::Kind;
      switch (d->kind) {
        case K::catalog_mismatch: {
          std::string message = d->message;
          if (catalog && (!initial.value.IsMap() || !expected.value.IsMap()))
            message += " (the problem's 'catalog' applies only to inline configurations; a configuration file names "
                       "its own)";
          fail(src, expected.key_mark(), message);
        }
        case K::type_counts_differ:
          fail(src, expected.key_mark(), d->message);
        case K::expected_id_missing:
        case K::expected_id_type: {
          const CellMarks& m = out.marks.cells.at(d->cell);
          throw ReadError{diagnostic_at(out.marks.file, m.id ? *m.id : m.cell, d->message)};
        }
      }
      fail(src, expected.key_mark(), d->message);
    }
    return p;
  } catch (const YAML::Exception& e) {
    throw ReadError{diagnostic_at(src.file, e.mark, e.msg)};
  }
}

}  // namespace

}  // namespace detail

Loaded<Problem> parse_problem(std::string_view text, const std::string& file, const std::string& base_dir) {
  using namespace detail;
  return guarded<Problem>(file, [&] {
    const Source src{file, base_dir};
    return read_problem(src, parse_document(text, src));
  });
}

Loaded<Problem> load_problem(const std::string& path) {
  using namespace detail;
  return guarded<Problem>(path, [&] {
    const FileText f = read_file(path);
    if (!f.text) fail_unreadable(path, f.error);
    const Source src{path, directory_of(path)};
    return read_problem(src, parse_document(*f.text, src));
  });
}

}  // namespace cellsat::io
