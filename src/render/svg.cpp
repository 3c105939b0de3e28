#include "cellsat/render.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <optional>
#include <string>
#include <unordered_set>
#include <utility>
#include <vector>

namespace cellsat {
namespace {

// The isometric camera looks at the body from one corner direction (±1, ±1, ±1): screen x
// runs along `right`, screen y (SVG: downwards) against `up` (world +z stays up), and
// depth grows towards the viewer.
struct Camera {
  Eigen::Vector3d to_viewer, right, up;
  explicit Camera(const std::array<int, 3>& corner) {
    to_viewer = Eigen::Vector3d(corner[0] < 0 ? -1 : 1, corner[1] < 0 ? -1 : 1, corner[2] < 0 ? -1 : 1).normalized();
    right = Eigen::Vector3d::UnitZ().cross(to_viewer).normalized();
    up = to_viewer.cross(right);
  }
  Eigen::Vector2d project(const Eigen::Vector3d& p) const { return {p.dot(right), -p.dot(up)}; }
};
// Light from above and a little from +x, so that the three visible faces of a cube differ.
Eigen::Vector3d light() { return Eigen::Vector3d(0.45, 0.25, 1.0).normalized(); }

constexpr double kLinkPiece = 0.5;    // longest piece a link is cut into for depth order
constexpr double kInset = 0.55;       // size of a functional face's mark, of the face's side
constexpr double kFaceFacing = 1e-6;  // a face is drawn when its normal is this far towards the viewer

struct Rgb {
  double r = 0, g = 0, b = 0;  // 0..1
};

Rgb from_hex(const std::string& hex) {
  const auto v = static_cast<std::uint32_t>(std::strtoul(hex.c_str() + 1, nullptr, 16));
  return {((v >> 16) & 0xff) / 255.0, ((v >> 8) & 0xff) / 255.0, (v & 0xff) / 255.0};
}

std::string to_hex(Rgb c) {
  auto byte = [](double x) { return static_cast<unsigned>(std::lround(std::clamp(x, 0.0, 1.0) * 255.0)); };
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", byte(c.r), byte(c.g), byte(c.b));
  return buf;
}

Rgb scaled(Rgb c, double k) { return {c.r * k, c.g * k, c.b * k}; }

// Lambert shading with an ambient floor: top faces lightest, the two sides apart.
double shade(const Eigen::Vector3d& normal) { return 0.5 + 0.5 * std::max(0.0, normal.dot(light())); }

Rgb from_hsl(double h, double s, double l) {
  const double c = (1 - std::abs(2 * l - 1)) * s, hp = h / 60.0;
  const double x = c * (1 - std::abs(std::fmod(hp, 2.0) - 1));
  Rgb r;
  if (hp < 1)
    r = {c, x, 0};
  else if (hp < 2)
    r = {x, c, 0};
  else if (hp < 3)
    r = {0, c, x};
  else if (hp < 4)
    r = {0, x, c};
  else if (hp < 5)
    r = {x, 0, c};
  else
    r = {c, 0, x};
  const double m = l - c / 2;
  return {r.r + m, r.g + m, r.b + m};
}

std::string escape(std::string_view text) {
  std::string out;
  for (char ch : text) switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += ch;
    }
  return out;
}

std::string number(double v) {
  if (std::abs(v) < 0.05) v = 0.0;  // no "-0.0"
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

// One polygon in screen units (cell sides), before it is placed in the picture.
struct Polygon {
  std::vector<Eigen::Vector2d> points;
  std::string fill;
  bool seamless = false;  // stroked in its own fill: a mesh's facets show no edges between them
};

// What is drawn as one unit, back to front: a cell, or a piece of a link. Its front faces
// never overlap one another (a convex box), so only pieces need ordering.
struct Piece {
  double depth = 0;
  std::size_t order = 0;  // ties keep the order of generation: deterministic output
  std::string group;      // the attributes of its <g>
  std::vector<Polygon> polygons;
};

// The corners of a box face: axis a (0..2), side s (±1), box given by its pose, centre
// and half sides in its own frame.
std::array<Eigen::Vector3d, 4> face_corners(const Eigen::Isometry3d& pose, const Eigen::Vector3d& centre,
                                            const Eigen::Vector3d& half, int a, int s, double shrink = 1.0) {
  const int b = (a + 1) % 3, c = (a + 2) % 3;
  Eigen::Vector3d mid = centre;
  mid[a] += s * half[a];
  Eigen::Vector3d eb = Eigen::Vector3d::Zero(), ec = Eigen::Vector3d::Zero();
  eb[b] = half[b] * shrink;
  ec[c] = half[c] * shrink;
  return {pose * (mid + eb + ec), pose * (mid - eb + ec), pose * (mid - eb - ec), pose * (mid + eb - ec)};
}

Polygon polygon(const Camera& camera, const std::array<Eigen::Vector3d, 4>& corners, const std::string& fill) {
  Polygon p;
  for (const Eigen::Vector3d& c : corners) p.points.push_back(camera.project(c));
  p.fill = fill;
  return p;
}

// The lattice position of a pose that rests on the lattice (integer centre, lattice axes).
std::optional<Vec3i> on_lattice(const Eigen::Isometry3d& pose) {
  const Eigen::Vector3d t = pose.translation();
  const Vec3i p{std::llround(t.x()), std::llround(t.y()), std::llround(t.z())};
  if ((t - p.cast()).cwiseAbs().maxCoeff() > 1e-6 || !Rotation::nearest(pose.linear())) return std::nullopt;
  return p;
}

std::optional<Dir> lattice_dir(const Eigen::Vector3d& n) {
  for (Dir d : kDirs)
    if ((n - unit(d).cast()).cwiseAbs().maxCoeff() < 1e-6) return d;
  return std::nullopt;
}

// A type's functional mesh (it lies in the empty positions in front of its functional
// faces): one piece per such position, ordered like a cell standing there, its facets
// facing the viewer sorted back to front among themselves.
void add_mesh(const Camera& camera, const Cell& cell, const CellType& type, const Eigen::Isometry3d& pose, Rgb colour,
              std::vector<Piece>& pieces) {
  const TriangleMesh& mesh = *type.mesh_geometry;
  const Eigen::Vector3d view = camera.to_viewer;
  std::array<std::vector<std::pair<double, Polygon>>, 6> facets;  // by the local face they stand on
  for (const auto& tri : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[tri[0]], b = mesh.vertices[tri[1]], c = mesh.vertices[tri[2]];
    const Eigen::Vector3d normal = (pose.linear() * (b - a).cross(c - a)).normalized();
    if (!(normal.dot(view) > kFaceFacing)) continue;  // counter-clockwise seen from outside
    const Eigen::Vector3d centre = (a + b + c) / 3.0;
    int axis = 0;
    centre.cwiseAbs().maxCoeff(&axis);
    const Dir local = make_dir(axis, centre[axis] < 0 ? -1 : 1);
    Polygon p;
    for (const Eigen::Vector3d& v : {a, b, c}) p.points.push_back(camera.project(pose * v));
    p.fill = to_hex(scaled(colour, 0.8 * shade(normal)));
    p.seamless = true;
    facets[static_cast<std::size_t>(local)].emplace_back((pose * centre).dot(view), std::move(p));
  }
  for (Dir local : kDirs) {
    auto& group = facets[static_cast<std::size_t>(local)];
    if (group.empty()) continue;
    std::stable_sort(group.begin(), group.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    Piece piece;
    piece.depth = (pose * unit(local).cast()).dot(view);
    piece.order = pieces.size();
    piece.group = "class=\"mesh\" data-id=\"" + escape(cell.id) + "\" stroke-width=\"0.4\"";
    for (auto& f : group) piece.polygons.push_back(std::move(f.second));
    pieces.push_back(std::move(piece));
  }
}

}  // namespace

std::string type_colour(std::string_view name) {
  // The default catalog (DESIGN §2): basic cells in calm hues, specialized in strong ones.
  static constexpr std::pair<const char*, const char*> kFixed[] = {
      {"controller", "#4e79a7"}, {"computation", "#59a14f"},   {"navigation", "#b07aa1"}, {"power", "#edc948"},
      {"thruster", "#e15759"},   {"communication", "#76b7b2"}, {"solar_panel", "#3b4e8c"}};
  for (const auto& [n, c] : kFixed)
    if (name == n) return c;
  // Any other name: a hue from its FNV-1a hash.
  std::uint32_t h = 2166136261u;
  for (char ch : name) h = (h ^ static_cast<unsigned char>(ch)) * 16777619u;
  return to_hex(from_hsl(static_cast<double>(h % 360u), 0.55, 0.55));
}

Scene resting_scene(const Configuration& body, const ArmModel& arm) {
  Scene s;
  s.carried.assign(body.size(), false);
  std::unordered_set<Vec3i, Vec3iHash> occupied;
  for (const Cell& c : body.cells()) {
    s.cells.push_back(cell_pose(c.at, c.orientation));
    occupied.insert(c.at);
  }
  if (!body.arm) return s;
  s.docked = *body.arm;
  const Site& base = (*body.arm)[0];
  const Site& other = (*body.arm)[1];
  const CellIndex bi = body.find(base.cell), oi = body.find(other.cell);
  if (bi == kNoCell || oi == kNoCell) return s;
  const Vec3i base_at = body.cell(bi).at;
  const DockSolutions sol = inverse_dock(arm, relative_site(base_at, base.face, body.cell(oi).at, other.face));
  const Eigen::Isometry3d B = site_frame(base_at, base.face);
  // The posture whose links pass through the fewest occupied positions (sampled every
  // 0.1 along them), then the one nearest the zero posture.
  int best = -1;
  std::pair<int, double> best_score{std::numeric_limits<int>::max(), 0.0};
  for (int i = 0; i < sol.count; ++i) {
    const ArmPose pose = forward(arm, sol.q[i]);
    int inside = 0;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d a = pose.points[k], b = pose.points[k + 1];
      const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.1)));
      for (int j = 0; j < n; ++j) {
        const Eigen::Vector3d p = B * (a + (b - a) * ((j + 0.5) / n));
        inside += occupied.count(Vec3i{std::llround(p.x()), std::llround(p.y()), std::llround(p.z())}) ? 1 : 0;
      }
    }
    const std::pair<int, double> score{inside, sol.q[i].cwiseAbs().sum()};
    if (best < 0 || score < best_score) {
      best = i;
      best_score = score;
    }
  }
  if (best < 0) return s;
  s.base = B;
  s.arm = forward(arm, sol.q[best]);
  return s;
}

std::string render_svg(const Configuration& body, const Scene& scene, const ArmModel& arm, const SvgOptions& o) {
  const Camera camera(o.view);
  const Eigen::Vector3d view = camera.to_viewer;
  std::vector<Piece> pieces;

  // Faces between two cells resting on the lattice are hidden: only such cells count as
  // neighbours (a cell in motion has left its position).
  const std::size_t n = std::min(body.size(), scene.cells.size());
  std::vector<std::optional<Vec3i>> resting(n);
  std::unordered_set<Vec3i, Vec3iHash> occupied;
  for (std::size_t i = 0; i < n; ++i)
    if ((resting[i] = on_lattice(scene.cells[i]))) occupied.insert(*resting[i]);

  const Eigen::Vector3d unit_half(0.5, 0.5, 0.5);
  for (std::size_t i = 0; i < n; ++i) {
    const Cell& cell = body.cell(static_cast<CellIndex>(i));
    const CellType& type = body.catalog().type(cell.type);
    const Eigen::Isometry3d& pose = scene.cells[i];
    const Rgb colour = from_hex(type_colour(type.name));
    const bool carried = i < scene.carried.size() && scene.carried[i];
    Piece piece;
    piece.depth = pose.translation().dot(view);
    piece.order = pieces.size();
    piece.group = "class=\"cell" + std::string(carried ? " carried" : "") + "\" data-id=\"" + escape(cell.id) +
                  "\" data-type=\"" + escape(type.name) + "\"";
    if (carried && o.highlight_carried) piece.group += " stroke=\"#ff1493\" stroke-width=\"2.5\"";
    for (Dir local : kDirs) {
      const Eigen::Vector3d normal = pose.linear() * unit(local).cast();
      if (normal.dot(view) <= kFaceFacing) continue;
      if (resting[i]) {
        const std::optional<Dir> d = lattice_dir(normal);
        if (d && occupied.count(step(*resting[i], *d))) continue;
      }
      const double k = shade(normal);
      const int a = axis_of(local), s = sign_of(local);
      piece.polygons.push_back(
          polygon(camera, face_corners(pose, Eigen::Vector3d::Zero(), unit_half, a, s), to_hex(scaled(colour, k))));
      // A functional face (no interface): a dark mark on it.
      if (!type.has_interface(local))
        piece.polygons.push_back(polygon(camera, face_corners(pose, Eigen::Vector3d::Zero(), unit_half, a, s, kInset),
                                         to_hex(scaled(colour, 0.35 * k))));
    }
    if (!piece.polygons.empty()) pieces.push_back(std::move(piece));
    if (o.meshes && type.mesh_geometry) add_mesh(camera, cell, type, pose, colour, pieces);
  }

  // The arm: each link a box, cut into short pieces so that ordering by centre works.
  if (scene.base) {
    const Rgb steel = from_hex("#c9ccd1");
    const double h = 0.5 * arm.link_width;
    for (int k = 0; k < 4; ++k) {
      const double len = arm.link_lengths[static_cast<std::size_t>(k)];
      const Eigen::Isometry3d frame = *scene.base * scene.arm.link_frames[static_cast<std::size_t>(k)];
      const int count = std::max(1, static_cast<int>(std::ceil(len / kLinkPiece)));
      const Eigen::Vector3d half(h, h, 0.5 * len / count);
      for (int j = 0; j < count; ++j) {
        const Eigen::Vector3d centre(0, 0, (j + 0.5) * len / count);
        Piece piece;
        piece.depth = (frame * centre).dot(view);
        piece.order = pieces.size();
        piece.group = "class=\"arm\" data-link=\"" + std::to_string(k) + "\"";
        for (Dir local : kDirs) {
          const int a = axis_of(local), s = sign_of(local);
          // Inner ends of pieces are covered by their neighbours.
          if (a == 2 && ((s < 0 && j > 0) || (s > 0 && j + 1 < count))) continue;
          const Eigen::Vector3d normal = frame.linear() * unit(local).cast();
          if (normal.dot(view) <= kFaceFacing) continue;
          piece.polygons.push_back(
              polygon(camera, face_corners(frame, centre, half, a, s), to_hex(scaled(steel, shade(normal)))));
        }
        if (!piece.polygons.empty()) pieces.push_back(std::move(piece));
      }
    }
  }

  std::sort(pieces.begin(), pieces.end(),
            [](const Piece& a, const Piece& b) { return a.depth != b.depth ? a.depth < b.depth : a.order < b.order; });

  // Layout: title on top, the drawing below it, the legend to its right.
  Eigen::Vector2d lo(0, 0), hi(0, 0);
  bool any = false;
  for (const Piece& p : pieces)
    for (const Polygon& poly : p.polygons)
      for (const Eigen::Vector2d& q : poly.points) {
        lo = any ? lo.cwiseMin(q) : q;
        hi = any ? hi.cwiseMax(q) : q;
        any = true;
      }
  struct Entry {
    std::string name, colour;
    std::size_t count = 0;
  };
  std::vector<Entry> legend;
  if (o.legend) {
    std::vector<std::size_t> count(body.catalog().size(), 0);
    for (const Cell& c : body.cells()) ++count[c.type];
    for (std::size_t t = 0; t < count.size(); ++t)
      if (count[t])
        legend.push_back({body.catalog().type(static_cast<TypeIndex>(t)).name,
                          type_colour(body.catalog().type(static_cast<TypeIndex>(t)).name), count[t]});
  }
  std::size_t longest = 0;
  for (const Entry& e : legend) longest = std::max(longest, e.name.size() + 2 + std::to_string(e.count).size());
  constexpr double kLine = 18.0, kFont = 13.0, kCharWidth = 7.5;  // a rough sans-serif advance
  const double title_h = o.title.empty() ? 0.0 : 26.0;
  const double legend_w = legend.empty() ? 0.0 : 22.0 + kCharWidth * static_cast<double>(longest);
  const double legend_h = kLine * static_cast<double>(legend.size());
  const double draw_w = (hi.x() - lo.x()) * o.scale, draw_h = (hi.y() - lo.y()) * o.scale;
  const double width = std::max(2 * o.margin + draw_w + (legend.empty() ? 0.0 : o.margin + legend_w),
                                2 * o.margin + kCharWidth * static_cast<double>(o.title.size()));
  const double height = 2 * o.margin + title_h + std::max(draw_h, legend_h);
  const double x0 = o.margin - lo.x() * o.scale, y0 = o.margin + title_h - lo.y() * o.scale;

  std::string svg;
  svg += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  svg += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + number(width) + "\" height=\"" + number(height) +
         "\" viewBox=\"0 0 " + number(width) + " " + number(height) + "\">\n";
  if (!o.title.empty()) svg += "<title>" + escape(o.title) + "</title>\n";
  svg += "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  svg += "<g stroke=\"#262626\" stroke-width=\"0.8\" stroke-linejoin=\"round\">\n";
  for (const Piece& p : pieces) {
    svg += "<g " + p.group + ">";
    for (const Polygon& poly : p.polygons) {
      svg += "<polygon points=\"";
      for (std::size_t j = 0; j < poly.points.size(); ++j) {
        if (j) svg += ' ';
        svg += number(x0 + poly.points[j].x() * o.scale) + "," + number(y0 + poly.points[j].y() * o.scale);
      }
      svg += "\" fill=\"" + poly.fill + "\"";
      if (poly.seamless) svg += " stroke=\"" + poly.fill + "\"";
      svg += "/>";
    }
    svg += "</g>\n";
  }
  svg += "</g>\n";
  const std::string font = "font-family=\"sans-serif\" font-size=\"" + number(kFont) + "\" fill=\"#262626\"";
  if (!o.title.empty())
    svg += "<text x=\"" + number(o.margin) + "\" y=\"" + number(o.margin + kFont) + "\" " + font + ">" +
           escape(o.title) + "</text>\n";
  if (!legend.empty()) {
    const double lx = o.margin + draw_w + o.margin, ly = o.margin + title_h;
    svg += "<g class=\"legend\" " + font + ">\n";
    for (std::size_t j = 0; j < legend.size(); ++j) {
      const double y = ly + kLine * static_cast<double>(j);
      svg += "<rect x=\"" + number(lx) + "\" y=\"" + number(y) + "\" width=\"12\" height=\"12\" fill=\"" +
             legend[j].colour + "\" stroke=\"#262626\" stroke-width=\"0.8\"/>";
      svg += "<text x=\"" + number(lx + 18) + "\" y=\"" + number(y + 11) + "\">" + escape(legend[j].name) + " " +
             std::to_string(legend[j].count) + "</text>\n";
    }
    svg += "</g>\n";
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace cellsat
