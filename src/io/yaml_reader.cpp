#include "yaml_reader.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <filesystem>
#include <sstream>
#include <system_error>

#include <nlohmann/json.hpp>
#include <yaml-cpp/eventhandler.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace cellsat::io::detail {

namespace fs = std::filesystem;

Diagnostic diagnostic_at(const std::string& file, const YAML::Mark& mark, std::string message) {
  Diagnostic d;
  d.file = file;
  if (!mark.is_null() && mark.line >= 0) {
    d.line = mark.line + 1;
    d.column = mark.column + 1;
  }
  d.message = std::move(message);
  return d;
}

void fail(const Source& src, const YAML::Mark& mark, std::string message) {
  throw ReadError{diagnostic_at(src.file, mark, std::move(message))};
}

void fail_unreadable(const std::string& file, const std::string& error) {
  throw ReadError{Diagnostic{file, 0, 0, "cannot read: " + error}};
}

// ---- files and paths ----------------------------------------------------------------

namespace {
std::string errno_text(int e) { return std::generic_category().message(e); }

// Closes a POSIX file descriptor on every path out.
struct Fd {
  int fd;
  explicit Fd(int f) : fd(f) {}
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
};
}  // namespace

FileText read_file(const std::string& path) {
  FileText out;
  const Fd f(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (f.fd < 0) {
    out.error = errno_text(errno);
    return out;
  }
  struct stat st {};
  if (::fstat(f.fd, &st) == 0 && S_ISDIR(st.st_mode)) {
    out.error = errno_text(EISDIR);
    return out;
  }
  std::string text;
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(f.fd, buffer, sizeof buffer);
    if (n < 0) {
      if (errno == EINTR) continue;
      out.error = errno_text(errno);
      return out;
    }
    if (n == 0) break;
    text.append(buffer, static_cast<std::size_t>(n));
  }
  out.text = std::move(text);
  return out;
}

std::optional<std::string> unreadable(const std::string& path) {
  const Fd f(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (f.fd < 0) return errno_text(errno);
  struct stat st {};
  if (::fstat(f.fd, &st) == 0 && S_ISDIR(st.st_mode)) return errno_text(EISDIR);
  char c = 0;
  for (;;) {
    if (::read(f.fd, &c, 1) >= 0) return std::nullopt;
    if (errno != EINTR) return errno_text(errno);
  }
}

std::string resolve(const std::string& base_dir, const std::string& ref) {
  const fs::path r(ref);
  if (r.is_absolute() || base_dir.empty()) return ref;
  return (fs::path(base_dir) / r).string();
}

std::string directory_of(const std::string& path) { return fs::path(path).parent_path().string(); }

std::string absolute_path(const std::string& path) {
  std::error_code ec;
  const fs::path p = fs::absolute(fs::path(path), ec);
  if (ec) return path;
  return p.lexically_normal().string();
}

std::string canonical_path(const std::string& path) {
  std::error_code ec;
  const fs::path p = fs::canonical(fs::path(path), ec);
  if (!ec) return p.string();
  const fs::path w = fs::weakly_canonical(fs::path(path), ec);
  if (!ec) return w.string();
  return absolute_path(path);
}

std::string stem_of(const std::string& path) { return fs::path(path).stem().string(); }

// ---- YAML documents -----------------------------------------------------------------

namespace {
// Counts documents and remembers where each starts; builds nothing.
struct DocumentCounter : YAML::EventHandler {
  std::vector<YAML::Mark> starts;
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};
}  // namespace

YAML::Node parse_document(std::string_view text, const Source& src) {
  const std::string s(text);
  // yaml-cpp 0.7 leaves a stray ',' at the top level of a document unconsumed:
  // YAML::Load then returns a null node silently, and YAML::LoadAll makes null documents
  // until memory runs out. So walk the documents first with a bounded loop: a document
  // that starts where the previous one started consumed nothing, and is a syntax error.
  DocumentCounter counter;
  try {
    std::istringstream in(s);
    YAML::Parser parser(in);
    while (counter.starts.size() < 3 && parser.HandleNextDocument(counter)) {
      const std::size_t n = counter.starts.size();
      if (n >= 2 && counter.starts[n - 1].pos == counter.starts[n - 2].pos) {
        const YAML::Mark& m = counter.starts[n - 1];
        const std::size_t pos = static_cast<std::size_t>(m.pos);
        fail(src, m,
             std::string("invalid YAML: unexpected '") + (pos < s.size() ? s.substr(pos, 1) : std::string()) + "'");
      }
    }
  } catch (const YAML::Exception& e) {
    fail(src, e.mark, "invalid YAML: " + e.msg);
  }
  if (counter.starts.empty()) return YAML::Node(YAML::NodeType::Null);
  if (counter.starts.size() > 1)
    fail(src, counter.starts[1], "a second YAML document begins here; a cellsat file holds exactly one");
  try {
    return YAML::Load(s);
  } catch (const YAML::Exception& e) {
    fail(src, e.mark, "invalid YAML: " + e.msg);
  }
}

std::string describe(const YAML::Node& node) {
  if (!node || node.IsNull()) return "nothing";
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a sequence";
  if (node.IsMap()) return "a mapping";
  return "an undefined value";
}

// ---- suggestions ----------------------------------------------------------------------

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

namespace {
std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}
}  // namespace

std::optional<std::string> nearest(std::string_view word, const std::vector<std::string>& candidates) {
  const std::string w = lower(word);
  for (const std::string& c : candidates)
    if (lower(c) == w) return c;
  std::optional<std::string> best;
  std::size_t best_distance = 3;
  for (const std::string& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d <= 2 && d < c.size() && d < best_distance) {
      best = c;
      best_distance = d;
    }
  }
  return best;
}

std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates) {
  if (auto n = nearest(word, candidates)) return "; did you mean '" + *n + "'?";
  return {};
}

std::string join(const std::vector<std::string>& words, std::string_view sep) {
  std::string out;
  for (const std::string& w : words) {
    if (!out.empty()) out += sep;
    out += w;
  }
  return out;
}

// ---- mappings -------------------------------------------------------------------------

namespace {
std::string where(const YAML::Mark& m) {
  return "line " + std::to_string(m.line + 1) + ", column " + std::to_string(m.column + 1);
}
}  // namespace

YAML::Mark MapReader::Entry::value_mark() const {
  if (!value || value.IsNull()) return key.Mark();
  return value.Mark();
}

MapReader::MapReader(const Source& src, const YAML::Node& node, std::string what, const YAML::Mark& fallback,
                     std::string_view shape)
    : src_(src), what_(std::move(what)) {
  const bool present = node && !node.IsNull();
  mark_ = present ? node.Mark() : fallback;
  if (!present || !node.IsMap()) {
    std::string message = what_ + " must be a mapping";
    if (!shape.empty()) message += " " + std::string(shape);
    fail(src_, mark_, message + ", found " + describe(node));
  }
  for (auto it = node.begin(); it != node.end(); ++it) {
    const YAML::Node key = it->first;
    const YAML::Node value = it->second;
    if (!key.IsScalar())
      fail(src_, key ? key.Mark() : mark_, "a key of " + what_ + " must be a name, found " + describe(key));
    std::string name = key.Scalar();
    const auto [it_first, fresh] = index_.emplace(name, entries_.size());
    if (!fresh)
      fail(src_, key.Mark(),
           "duplicate key '" + name + "' in " + what_ + " (first at " +
               where(entries_[it_first->second].key.Mark()) + ")");
    entries_.push_back(Entry{std::move(name), key, value});
  }
}

void MapReader::check_keys(const std::vector<std::string>& known) const {
  for (const Entry& e : entries_) {
    if (std::find(known.begin(), known.end(), e.name) != known.end()) continue;
    std::string message = "unknown key '" + e.name + "' in " + what_;
    const std::string hint = did_you_mean(e.name, known);
    if (!hint.empty())
      message += hint;
    else
      message += " (known keys: " + join(known) + ")";
    fail(src_, e.key_mark(), message);
  }
}

const MapReader::Entry* MapReader::find(std::string_view key) const {
  const auto it = index_.find(std::string(key));
  return it == index_.end() ? nullptr : &entries_[it->second];
}

const MapReader::Entry& MapReader::require(std::string_view key, std::string_view hint) const {
  if (const Entry* e = find(key)) return *e;
  std::string message = "missing '" + std::string(key) + "' in " + what_;
  if (!hint.empty()) message += " " + std::string(hint);
  fail(src_, mark_, message);
}

void check_header(const MapReader& map, std::string_view expected, bool required) {
  const Source& src = map.source();
  const std::string want(expected);
  const MapReader::Entry* format = map.find("format");
  if (!format) {
    if (required) fail(src, map.mark(), "missing 'format' in " + map.what() + " (expected 'format: " + want + "')");
  } else {
    if (!format->value.IsScalar())
      fail(src, format->value_mark(), "expected format '" + want + "', found " + describe(format->value));
    const std::string found = format->value.Scalar();
    if (found != want) {
      std::string message = "expected format '" + want + "', found '" + found + "'";
      static constexpr const char* kKinds[][2] = {{"cellsat-catalog", "a catalog"},
                                                  {"cellsat-config", "a configuration"},
                                                  {"cellsat-problem", "a problem"},
                                                  {"cellsat-plan", "a plan"}};
      for (const auto& kind : kKinds)
        if (found == kind[0]) message += ": this is " + std::string(kind[1]) + " file";
      fail(src, format->value_mark(), message);
    }
  }
  const MapReader::Entry* version = map.find("version");
  if (!version) {
    if (required) fail(src, map.mark(), "missing 'version' in " + map.what() + " (expected 'version: 1')");
    return;
  }
  bool too_large = false;
  const std::optional<std::int32_t> v =
      version->value.IsScalar() && version->value.Tag() != "!" ? parse_int32(version->value.Scalar(), &too_large)
                                                               : std::nullopt;
  if (!v && !too_large) {
    const bool quoted = version->value.IsScalar() && version->value.Tag() == "!";
    fail(src, version->value_mark(),
         "'version' must be the integer 1, found " + std::string(quoted ? "the quoted string " : "") +
             describe(version->value));
  }
  if (too_large || *v != 1)
    fail(src, version->value_mark(),
         "unsupported version " + version->value.Scalar() + " (this reader knows version 1 of " + want + ")");
}

// ---- scalars --------------------------------------------------------------------------

std::string read_string(const Source& src, const MapReader::Entry& e, std::string_view what) {
  if (!e.value.IsScalar())
    fail(src, e.value_mark(), std::string(what) + " must be a string, found " + describe(e.value));
  return e.value.Scalar();
}

std::optional<std::int32_t> parse_int32(std::string_view text, bool* out_of_range) {
  if (out_of_range) *out_of_range = false;
  std::size_t i = 0;
  bool negative = false;
  if (i < text.size() && (text[i] == '+' || text[i] == '-')) negative = text[i++] == '-';
  if (i == text.size()) return std::nullopt;
  for (std::size_t j = i; j < text.size(); ++j)
    if (text[j] < '0' || text[j] > '9') return std::nullopt;
  while (i + 1 < text.size() && text[i] == '0') ++i;  // leading zeros are decimal
  if (text.size() - i > 10) {
    if (out_of_range) *out_of_range = true;
    return std::nullopt;
  }
  std::int64_t v = 0;
  for (; i < text.size(); ++i) v = v * 10 + (text[i] - '0');
  if (negative) v = -v;
  if (v < INT32_MIN || v > INT32_MAX) {
    if (out_of_range) *out_of_range = true;
    return std::nullopt;
  }
  return static_cast<std::int32_t>(v);
}

std::int32_t read_int32(const Source& src, const YAML::Node& node, const YAML::Mark& mark, std::string_view what) {
  const std::string w(what);
  if (!node || !node.IsScalar()) fail(src, mark, w + " must be an integer, found " + describe(node));
  if (node.Tag() == "!")
    fail(src, mark, w + " must be an integer, found the quoted string '" + node.Scalar() + "'");
  bool too_large = false;
  const std::optional<std::int32_t> v = parse_int32(node.Scalar(), &too_large);
  if (too_large)
    fail(src, mark, w + " is " + node.Scalar() + ", outside the 32-bit integer range [-2147483648, 2147483647]");
  if (!v) fail(src, mark, w + " must be a decimal integer, found '" + node.Scalar() + "'");
  return *v;
}

Dir read_dir(const Source& src, const YAML::Node& node, const YAML::Mark& mark, std::string_view what) {
  const std::string w(what);
  if (!node || !node.IsScalar())
    fail(src, mark, w + " must be one of +x -x +y -y +z -z, found " + describe(node));
  const std::string text = node.Scalar();
  if (auto d = parse_dir(text)) return *d;
  std::string message = w + " must be one of +x -x +y -y +z -z, found '" + text + "'";
  // Common slips: "+X", "x" (no sign).
  std::string guess = lower(text);
  if (guess.size() == 1) guess = "+" + guess;
  if (auto d = parse_dir(guess)) message += "; did you mean '" + std::string(to_string(*d)) + "'?";
  fail(src, mark, message);
}

Vec3i read_position(const Source& src, const MapReader::Entry& e) {
  const YAML::Node& v = e.value;
  if (!v.IsSequence() || v.size() != 3) {
    std::string found = describe(v);
    if (v.IsSequence()) found = std::to_string(v.size()) + (v.size() == 1 ? " value" : " values");
    fail(src, e.value_mark(), "'" + e.name + "' must be three integers [x, y, z], found " + found);
  }
  static constexpr const char* kAxes[] = {"x", "y", "z"};
  std::int64_t c[3] = {0, 0, 0};
  for (std::size_t i = 0; i < 3; ++i) {
    const YAML::Node item = v[i];
    c[i] = read_int32(src, item, item ? item.Mark() : e.value_mark(),
                      std::string("coordinate ") + kAxes[i] + " of '" + e.name + "'");
  }
  return Vec3i{c[0], c[1], c[2]};
}

Rotation read_orientation(const Source& src, const MapReader::Entry& e) {
  const MapReader m(src, e.value, "orientation", e.value_mark(), "{z: DIR, x: DIR}");
  m.check_keys({"z", "x"});
  const MapReader::Entry& z = m.require("z", "(where the cell's local +z points)");
  const Dir zd = read_dir(src, z.value, z.value_mark(), "orientation z");
  const MapReader::Entry* x = m.find("x");
  if (!x) return Rotation::from_z(zd);
  const Dir xd = read_dir(src, x->value, x->value_mark(), "orientation x");
  const std::optional<Rotation> r = Rotation::from_axes(zd, xd);
  if (!r)
    fail(src, x->value_mark(),
         "orientation x " + std::string(to_string(xd)) + " must be perpendicular to z " +
             std::string(to_string(zd)));
  return *r;
}

}  // namespace cellsat::io::detail

// ---- detect_kind ----------------------------------------------------------------------

namespace cellsat::io {

namespace {
std::optional<FileKind> kind_of_format(std::string_view format) {
  if (format == "cellsat-catalog") return FileKind::catalog;
  if (format == "cellsat-config") return FileKind::configuration;
  if (format == "cellsat-problem") return FileKind::problem;
  if (format == "cellsat-plan") return FileKind::plan;
  return std::nullopt;
}
}  // namespace

Loaded<FileKind> detect_kind(const std::string& path) {
  using namespace detail;
  return guarded<FileKind>(path, [&] {
    const FileText f = read_file(path);
    if (!f.text) fail_unreadable(path, f.error);
    const std::string& text = *f.text;
    // Plans are JSON and may be large: try a JSON parse first, which is much faster
    // than yaml-cpp; anything it does not settle is read as YAML for a positioned error.
    const std::size_t first = text.find_first_not_of(" \t\r\n");
    if (first != std::string::npos && text[first] == '{') {
      const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
      if (j.is_object()) {
        const auto it = j.find("format");
        if (it != j.end() && it->is_string())
          if (auto k = kind_of_format(it->get<std::string>())) return *k;
      }
    }
    const Source src{path, directory_of(path)};
    const MapReader top(src, parse_document(text, src), "cellsat file", YAML::Mark(), "with a 'format' key");
    const MapReader::Entry& format = top.require("format", "(cellsat-catalog, cellsat-config, cellsat-problem or cellsat-plan)");
    const std::string found = format.value.IsScalar() ? format.value.Scalar() : std::string();
    if (auto k = kind_of_format(found)) return *k;
    fail(src, format.value_mark(),
         "unknown format " + describe(format.value) +
             " (expected cellsat-catalog, cellsat-config, cellsat-problem or cellsat-plan)");
  });
}

}  // namespace cellsat::io
