// Catalog files (DESIGN §2): format, version, types: {NAME: {class, functional, mesh}}.
#include <limits>

#include "mesh_io.hpp"
#include "yaml_reader.hpp"

namespace cellsat::io {

namespace detail {

namespace {

std::uint8_t read_functional(const Source& src, const MapReader::Entry& e, const std::string& type_name) {
  const YAML::Node& v = e.value;
  if (!v.IsSequence())
    fail(src, e.value_mark(),
         "'functional' of type '" + type_name + "' must be a sequence of directions such as [+z], found " +
             describe(v));
  std::uint8_t faces = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const YAML::Node item = v[i];
    const YAML::Mark mark = item ? item.Mark() : e.value_mark();
    const Dir d = read_dir(src, item, mark, "functional face of type '" + type_name + "'");
    if (faces & bit(d))
      fail(src, mark, "functional face " + std::string(to_string(d)) + " of type '" + type_name + "' is listed twice");
    faces |= bit(d);
  }
  return faces;
}

std::string faces_text(std::uint8_t faces) {
  std::vector<std::string> out;
  for (Dir d : kDirs)
    if (faces & bit(d)) out.emplace_back(to_string(d));
  return join(out, " ");
}

}  // namespace

std::shared_ptr<const Catalog> read_catalog(const Source& src, const YAML::Node& root) {
  try {
    const MapReader top(src, root, "catalog file", YAML::Mark(), "with 'format: cellsat-catalog'");
    check_header(top, "cellsat-catalog");
    top.check_keys({"format", "version", "types"});
    const MapReader::Entry& types_entry = top.require("types", "(a mapping of type names to {class, functional, mesh})");
    const MapReader types(src, types_entry.value, "types", types_entry.value_mark(),
                          "of type names to {class, functional, mesh}");
    if (types.entries().empty())
      fail(src, types_entry.value_mark(), "'types' must name at least one cell type");
    if (types.entries().size() > std::numeric_limits<TypeIndex>::max())
      fail(src, types_entry.key_mark(), "too many cell types (at most 65535)");

    auto catalog = std::make_shared<Catalog>();
    for (const MapReader::Entry& t : types.entries()) {
      const std::string& name = t.name;
      if (name.empty()) fail(src, t.key_mark(), "a cell type needs a non-empty name");
      const std::string what = "type '" + name + "'";
      const MapReader m(src, t.value, what, t.key_mark(), "{class: basic|specialized, functional: [DIR...], mesh: PATH}");
      m.check_keys({"class", "functional", "mesh"});

      const MapReader::Entry& cls = m.require("class", "(basic or specialized)");
      const std::string cls_text = read_string(src, cls, "'class' of " + what);
      CellClass cell_class = CellClass::basic;
      if (cls_text == "basic") {
        cell_class = CellClass::basic;
      } else if (cls_text == "specialized") {
        cell_class = CellClass::specialized;
      } else {
        fail(src, cls.value_mark(),
             "unknown class '" + cls_text + "' of " + what + " (expected basic or specialized)" +
                 did_you_mean(cls_text, {"basic", "specialized"}));
      }

      std::uint8_t functional = 0;
      const MapReader::Entry* f = m.find("functional");
      if (f) functional = read_functional(src, *f, name);
      if (cell_class == CellClass::basic && functional != 0)
        fail(src, f->value_mark(),
             "a basic type has no functional faces, but " + what + " lists " + faces_text(functional) +
                 " (make it specialized, or drop 'functional')");
      if (cell_class == CellClass::specialized && functional == 0)
        fail(src, f ? f->value_mark() : m.mark(),
             "a specialized type needs at least one functional face, but " + what +
                 (f ? " lists none" : " has no 'functional'"));
      if (functional == 0x3F)
        fail(src, f->value_mark(),
             "every face of " + what + " is functional; a cell needs at least one interface to connect");

      std::string mesh;
      std::shared_ptr<const TriangleMesh> geometry;
      if (const MapReader::Entry* me = m.find("mesh")) {
        const std::string ref = read_string(src, *me, "'mesh' of " + what);
        if (ref.empty()) fail(src, me->value_mark(), "'mesh' of " + what + " must be a path, found an empty string");
        const std::string path = resolve(src.base_dir, ref);
        if (auto error = unreadable(path))
          fail(src, me->value_mark(),
               "cannot read mesh '" + ref + "' of " + what + " (" + absolute_path(path) + "): " + *error);
        mesh = canonical_path(path);
        MeshRead read = read_mesh(path);
        if (!read.mesh)
          fail(src, me->value_mark(), "cannot load mesh '" + ref + "' of " + what + " (" + mesh + "): " + read.error);
        const std::string outside = mesh_outside(*read.mesh, functional);
        if (!outside.empty())
          fail(src, me->value_mark(),
               "mesh '" + ref + "' of " + what + " must lie in the cell and the empty positions in front of its "
               "functional faces (DESIGN §2), but " + outside);
        geometry = std::move(read.mesh);
      }
      catalog->add(name, cell_class, functional, std::move(mesh), std::move(geometry));
    }
    catalog->origin = canonical_path(src.file);
    return catalog;
  } catch (const YAML::Exception& e) {
    throw ReadError{diagnostic_at(src.file, e.mark, e.msg)};
  }
}

std::shared_ptr<const Catalog> resolve_catalog(const Source& src, const MapReader::Entry& e, CatalogCache& cache) {
  const std::string ref = read_string(src, e, "'catalog'");
  if (ref == "default") return Configuration::default_catalog_ptr();
  if (ref.empty())
    fail(src, e.value_mark(), "'catalog' must be 'default' or the path of a catalog file, found an empty string");
  const std::string path = resolve(src.base_dir, ref);
  const FileText file = read_file(path);
  if (!file.text)
    fail(src, e.value_mark(), "cannot read catalog '" + ref + "' (" + absolute_path(path) + "): " + file.error);
  const std::string key = canonical_path(path);
  if (auto it = cache.find(key); it != cache.end()) return it->second;
  const Source inner{path, directory_of(path)};
  std::shared_ptr<const Catalog> catalog = read_catalog(inner, parse_document(*file.text, inner));
  cache.emplace(key, catalog);
  return catalog;
}

}  // namespace detail

Loaded<std::shared_ptr<const Catalog>> parse_catalog(std::string_view text, const std::string& file,
                                                     const std::string& base_dir) {
  using namespace detail;
  return guarded<std::shared_ptr<const Catalog>>(file, [&] {
    const Source src{file, base_dir};
    return read_catalog(src, parse_document(text, src));
  });
}

Loaded<std::shared_ptr<const Catalog>> load_catalog(const std::string& path) {
  using namespace detail;
  return guarded<std::shared_ptr<const Catalog>>(path, [&] {
    const FileText f = read_file(path);
    if (!f.text) fail_unreadable(path, f.error);
    const Source src{path, directory_of(path)};
    return read_catalog(src, parse_document(*f.text, src));
  });
}

}  // namespace cellsat::io
