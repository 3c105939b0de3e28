// A plan as an animated glTF 2.0 binary (docs/export.md): the scene is built as an aiScene
// from PlanReplay, written by assimp's "glb2" exporter into memory, then its JSON chunk
// is mended where assimp 5.2 gets glTF wrong (below) and the plan's steps are added as
// extras, and the file is written atomically. assimp stays private to cellsat_io.
#include "cellsat/export.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <limits>
#include <map>
#include <memory>
#include <string_view>
#include <vector>

#include <assimp/Exporter.hpp>
#include <assimp/material.h>
#include <assimp/scene.h>
#include <nlohmann/json.hpp>

#include "cellsat/replay.hpp"

namespace cellsat::io {

std::string cell_node_name(const std::string& cell_id) { return "cell " + cell_id; }
std::string arm_link_node_name(int k) { return "arm link " + std::to_string(k); }

namespace {

using Json = nlohmann::json;

// ---- colours ---------------------------------------------------------------------------

struct Rgb {
  float r, g, b;
};

// Fixed colours for the default catalog's types, so that every export of the default
// cells looks alike; other types get a colour from a hash of their name (stable across runs).
Rgb type_colour(const std::string& name) {
  static const std::map<std::string, Rgb> palette = {
      {"controller", {0.90f, 0.72f, 0.20f}},    {"computation", {0.25f, 0.52f, 0.88f}},
      {"navigation", {0.30f, 0.72f, 0.42f}},    {"power", {0.84f, 0.30f, 0.25f}},
      {"thruster", {0.55f, 0.55f, 0.60f}},      {"communication", {0.62f, 0.40f, 0.84f}},
      {"solar_panel", {0.16f, 0.22f, 0.48f}},
  };
  if (const auto it = palette.find(name); it != palette.end()) return it->second;
  std::uint32_t h = 2166136261u;  // FNV-1a
  for (unsigned char c : name) h = (h ^ c) * 16777619u;
  // Hue from the hash, saturation and value fixed: distinct, never too dark or too pale.
  const float hue = static_cast<float>(h % 360u) / 60.0f, s = 0.55f, v = 0.85f;
  const float c = v * s, x = c * (1.0f - std::fabs(std::fmod(hue, 2.0f) - 1.0f)), m = v - c;
  const int sector = static_cast<int>(hue) % 6;
  const Rgb rgb[6] = {{c, x, 0}, {x, c, 0}, {0, c, x}, {0, x, c}, {x, 0, c}, {c, 0, x}};
  return {rgb[sector].r + m, rgb[sector].g + m, rgb[sector].b + m};
}
constexpr Rgb kArmColour{0.92f, 0.92f, 0.94f};

aiMaterial* make_material(const std::string& name, Rgb rgb) {
  auto* m = new aiMaterial();
  const aiString n(name);
  m->AddProperty(&n, AI_MATKEY_NAME);
  const aiColor4D colour(rgb.r, rgb.g, rgb.b, 1.0f);
  m->AddProperty(&colour, 1, AI_MATKEY_BASE_COLOR);
  m->AddProperty(&colour, 1, AI_MATKEY_COLOR_DIFFUSE);
  // glTF's default metallic factor is 1, which renders black without an environment map.
  const float metallic = 0.0f, roughness = 0.6f;
  m->AddProperty(&metallic, 1, AI_MATKEY_METALLIC_FACTOR);
  m->AddProperty(&roughness, 1, AI_MATKEY_ROUGHNESS_FACTOR);
  return m;
}

// ---- meshes ----------------------------------------------------------------------------

// Triangles (CCW seen from outside) in a node's frame.
using Triangles = std::vector<std::array<Eigen::Vector3d, 3>>;

// The box [lo, hi] as 12 outward triangles.
void add_box(Triangles& out, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const Eigen::Vector3d centre = (lo + hi) / 2, half = (hi - lo) / 2;
  for (int a = 0; a < 3; ++a)
    for (int s : {1, -1}) {
      // u × v = the outward normal, so that (00, 10, 11) turns counter-clockwise seen from outside.
      Eigen::Vector3d n = Eigen::Vector3d::Zero(), u = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
      n[a] = s * half[a];
      u[(a + 1) % 3] = half[(a + 1) % 3];
      v[(a + 2) % 3] = half[(a + 2) % 3];
      if (s < 0) std::swap(u, v);
      const Eigen::Vector3d c = centre + n;
      const Eigen::Vector3d p00 = c - u - v, p10 = c + u - v, p11 = c + u + v, p01 = c - u + v;
      out.push_back({p00, p10, p11});
      out.push_back({p00, p11, p01});
    }
}

// Flat-shaded: each triangle its own three vertices with the face normal, so that cube
// edges stay sharp in any viewer.
aiMesh* make_mesh(const std::string& name, const Triangles& tris, unsigned material) {
  auto* m = new aiMesh();
  m->mName = aiString(name);
  m->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  m->mMaterialIndex = material;
  m->mNumVertices = static_cast<unsigned>(3 * tris.size());
  m->mVertices = new aiVector3D[m->mNumVertices];
  m->mNormals = new aiVector3D[m->mNumVertices];
  m->mNumFaces = static_cast<unsigned>(tris.size());
  m->mFaces = new aiFace[m->mNumFaces];
  for (std::size_t f = 0; f < tris.size(); ++f) {
    const auto& t = tris[f];
    Eigen::Vector3d n = (t[1] - t[0]).cross(t[2] - t[0]);
    if (n.norm() > 0) n.normalize();
    aiFace& face = m->mFaces[f];
    face.mNumIndices = 3;
    face.mIndices = new unsigned[3];
    for (int i = 0; i < 3; ++i) {
      const auto v = static_cast<unsigned>(3 * f + i);
      m->mVertices[v] = aiVector3D(static_cast<ai_real>(t[i].x()), static_cast<ai_real>(t[i].y()),
                                   static_cast<ai_real>(t[i].z()));
      m->mNormals[v] = aiVector3D(static_cast<ai_real>(n.x()), static_cast<ai_real>(n.y()), static_cast<ai_real>(n.z()));
      face.mIndices[i] = v;
    }
  }
  return m;
}

// A type's geometry: the unit cube centred on the origin, and its functional mesh in the
// same mesh (one material per type; assimp's exporter mishandles nodes with several meshes).
Triangles cell_triangles(const CellType& type) {
  Triangles tris;
  add_box(tris, Eigen::Vector3d::Constant(-0.5), Eigen::Vector3d::Constant(0.5));
  if (type.mesh_geometry)
    for (const auto& t : type.mesh_geometry->triangles)
      tris.push_back({type.mesh_geometry->vertices[t[0]], type.mesh_geometry->vertices[t[1]],
                      type.mesh_geometry->vertices[t[2]]});
  return tris;
}

// ---- keys ------------------------------------------------------------------------------

struct Key {
  double t;  // seconds of plan time
  Eigen::Isometry3d pose;
  bool pinned;  // the first or last key of a step: never dropped for a row next to it
};

// Keys must rise strictly (glTF) and are written as float seconds, so two keys closer than
// `gap` may not be told apart: a row that close to the previous key replaces it, unless that
// one is pinned (a step's first or last), and then the row adds nothing visible.
void add_key(std::vector<Key>& keys, double t, const Eigen::Isometry3d& pose, bool pinned, double gap) {
  while (!keys.empty() && t - keys.back().t < gap && !keys.back().pinned) keys.pop_back();
  if (!keys.empty() && t - keys.back().t < gap) {
    if (!pinned) return;
    keys.back() = {std::max(t, keys.back().t), pose, true};  // a later step's boundary wins
    return;
  }
  keys.push_back({t, pose, pinned});
}

aiMatrix4x4 to_ai(const Eigen::Isometry3d& p) {
  const Eigen::Matrix4d m = p.matrix();
  return aiMatrix4x4(static_cast<ai_real>(m(0, 0)), static_cast<ai_real>(m(0, 1)), static_cast<ai_real>(m(0, 2)),
                     static_cast<ai_real>(m(0, 3)), static_cast<ai_real>(m(1, 0)), static_cast<ai_real>(m(1, 1)),
                     static_cast<ai_real>(m(1, 2)), static_cast<ai_real>(m(1, 3)), static_cast<ai_real>(m(2, 0)),
                     static_cast<ai_real>(m(2, 1)), static_cast<ai_real>(m(2, 2)), static_cast<ai_real>(m(2, 3)), 0, 0, 0, 1);
}

constexpr double kTicksPerSecond = 1000.0;  // milliseconds, as assimp's importer reports glTF times

aiNodeAnim* make_channel(const std::string& node, const std::vector<Key>& keys) {
  auto* ch = new aiNodeAnim();
  ch->mNodeName = aiString(node);
  ch->mNumPositionKeys = ch->mNumRotationKeys = static_cast<unsigned>(keys.size());
  ch->mPositionKeys = new aiVectorKey[keys.size()];
  ch->mRotationKeys = new aiQuatKey[keys.size()];
  Eigen::Quaterniond previous = Eigen::Quaterniond::Identity();
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const double tick = keys[i].t * kTicksPerSecond;
    const Eigen::Vector3d p = keys[i].pose.translation();
    Eigen::Quaterniond q(keys[i].pose.linear());
    q.normalize();
    // q and -q are one rotation; keeping neighbours in one hemisphere makes every viewer
    // interpolate the short way.
    if (i > 0 && q.dot(previous) < 0) q.coeffs() = -q.coeffs();
    previous = q;
    ch->mPositionKeys[i] = aiVectorKey(tick, aiVector3D(static_cast<ai_real>(p.x()), static_cast<ai_real>(p.y()),
                                                        static_cast<ai_real>(p.z())));
    ch->mRotationKeys[i] =
        aiQuatKey(tick, aiQuaternion(static_cast<ai_real>(q.w()), static_cast<ai_real>(q.x()),
                                     static_cast<ai_real>(q.y()), static_cast<ai_real>(q.z())));
  }
  return ch;
}

// ---- the scene -------------------------------------------------------------------------

struct Built {
  std::unique_ptr<aiScene> scene;
  std::map<std::string, Eigen::Vector3d> rest;  // every child node's rest translation
  std::size_t channels = 0, keys = 0;
};

Built build_scene(const PlanReplay& replay, const Configuration& initial, const ArmModel& arm) {
  Built out;
  out.scene = std::make_unique<aiScene>();
  aiScene& scene = *out.scene;
  const Catalog& catalog = initial.catalog();
  const bool has_arm = replay.steps() > 0;

  // Materials and meshes: one per type the body uses, then the arm's.
  std::vector<aiMaterial*> materials;
  std::vector<aiMesh*> meshes;
  std::map<TypeIndex, unsigned> mesh_of_type;
  for (const Cell& c : initial.cells()) {
    if (mesh_of_type.count(c.type)) continue;
    const CellType& type = catalog.type(c.type);
    materials.push_back(make_material("material " + type.name, type_colour(type.name)));
    mesh_of_type[c.type] = static_cast<unsigned>(meshes.size());
    meshes.push_back(make_mesh("mesh " + type.name, cell_triangles(type), static_cast<unsigned>(materials.size() - 1)));
  }
  unsigned first_link_mesh = static_cast<unsigned>(meshes.size());
  if (has_arm) {
    materials.push_back(make_material("material arm", kArmColour));
    const double h = arm.link_width / 2;
    for (int k = 0; k < 4; ++k) {
      Triangles box;  // along the link frame's z, from its start (DESIGN §4, ArmPose::link_frames)
      add_box(box, Eigen::Vector3d(-h, -h, 0), Eigen::Vector3d(h, h, arm.link_lengths[static_cast<std::size_t>(k)]));
      meshes.push_back(make_mesh("mesh arm link " + std::to_string(k + 1), box,
                                 static_cast<unsigned>(materials.size() - 1)));
    }
  }
  scene.mNumMaterials = static_cast<unsigned>(materials.size());
  scene.mMaterials = new aiMaterial*[materials.size()];
  std::copy(materials.begin(), materials.end(), scene.mMaterials);
  scene.mNumMeshes = static_cast<unsigned>(meshes.size());
  scene.mMeshes = new aiMesh*[meshes.size()];
  std::copy(meshes.begin(), meshes.end(), scene.mMeshes);

  // Keys: the arm's links in every row of every step, a carried cell in every row of its
  // carries. Times on the plan's axis: step k starts at start_of(k). The jump between
  // steps (the base may change ends) happens within `gap` before the next step starts: a
  // step's last row at next - gap, the next step's first row at next - gap / 2, so that a
  // viewer at exactly next shows the next step's start even after float rounding of the
  // key times, and never blends across the jump for longer than that.
  const double duration = replay.duration();
  const double gap = std::max(1e-3, 64 * duration * std::numeric_limits<float>::epsilon());
  const double spacing = gap / 4;  // keys closer than this are merged (add_key)
  std::vector<std::vector<Key>> cell_keys(initial.size());
  std::array<std::vector<Key>, 4> link_keys;
  for (std::size_t k = 0; k < replay.steps(); ++k) {
    const Step& st = replay.plan().steps[k];
    const JointTrajectory& rows = st.joints;
    const Scene first = replay.before_step(k);
    const Configuration& after = replay.body_before(k + 1);
    const double start = replay.start_of(k), next = replay.start_of(k + 1);
    const bool last_step = k + 1 == replay.steps();
    for (std::size_t r = 0; r < rows.t.size(); ++r) {
      const bool is_last = r + 1 == rows.t.size();
      double t = start + rows.t[r];
      if (r == 0 && k > 0) t = start - gap / 2;
      Scene s;
      if (is_last) {
        // The step's own last row, exactly: the arm in it, carried cells where they land.
        s = first;
        s.arm = forward(arm, rows.q.back());
        for (CellIndex i = 0; i < initial.size(); ++i)
          if (s.carried[i]) s.cells[i] = cell_pose(after.cell(i).at, after.cell(i).orientation);
        t = last_step ? next : std::max(start, next - gap);
      } else {
        s = replay.at(start + rows.t[r]);
        if (s.step != k) continue;  // a zero-length step: its rows are all at its end
      }
      const bool pinned = r == 0 || is_last;
      for (int j = 0; j < 4; ++j) add_key(link_keys[j], t, *s.base * s.arm.link_frames[j], pinned, spacing);
      for (CellIndex i = 0; i < initial.size(); ++i)
        if (first.carried[i]) add_key(cell_keys[i], t, s.cells[i], pinned, spacing);
    }
  }

  // Nodes: the root (never animated: assimp writes it as a matrix), the cells in the
  // initial configuration's order, then the links. Rest poses: the initial body, the arm
  // before the first step.
  auto* root = new aiNode(kExportRootName);
  scene.mRootNode = root;
  std::vector<aiNode*> children;
  std::vector<aiNodeAnim*> channels;
  auto add_node = [&](const std::string& name, unsigned mesh, const Eigen::Isometry3d& rest,
                      const std::vector<Key>& keys) {
    auto* n = new aiNode(name);
    n->mParent = root;
    n->mTransformation = to_ai(rest);
    n->mNumMeshes = 1;
    n->mMeshes = new unsigned[1]{mesh};
    children.push_back(n);
    out.rest[name] = rest.translation();
    if (!keys.empty()) {
      channels.push_back(make_channel(name, keys));
      out.keys += keys.size();
    }
  };
  const Scene at_start = replay.before_step(0);
  for (CellIndex i = 0; i < initial.size(); ++i)
    add_node(cell_node_name(initial.cell(i).id), mesh_of_type.at(initial.cell(i).type), at_start.cells[i], cell_keys[i]);
  if (has_arm)
    for (int j = 0; j < 4; ++j)
      add_node(arm_link_node_name(j + 1), first_link_mesh + static_cast<unsigned>(j),
               *at_start.base * at_start.arm.link_frames[j], link_keys[j]);
  root->mNumChildren = static_cast<unsigned>(children.size());
  root->mChildren = new aiNode*[children.size()];
  std::copy(children.begin(), children.end(), root->mChildren);

  if (!channels.empty()) {
    auto* anim = new aiAnimation();
    anim->mName = aiString(kExportAnimationName);
    anim->mTicksPerSecond = kTicksPerSecond;  // 0 would give NaN key times
    anim->mDuration = duration * kTicksPerSecond;
    anim->mNumChannels = static_cast<unsigned>(channels.size());
    anim->mChannels = new aiNodeAnim*[channels.size()];
    std::copy(channels.begin(), channels.end(), anim->mChannels);
    scene.mNumAnimations = 1;
    scene.mAnimations = new aiAnimation*[1]{anim};
  }
  out.channels = channels.size();
  return out;
}

// ---- mending assimp's glTF ---------------------------------------------------------------

Json site_json(const Site& s) { return {{"cell", s.cell}, {"face", std::string(to_string(s.face))}}; }

// The plan's steps on the animation's time axis, for viewers (docs/export.md).
Json plan_extras(const Problem& problem, const PlanReplay& replay) {
  Json steps = Json::array();
  for (std::size_t k = 0; k < replay.steps(); ++k) {
    const Step& st = replay.plan().steps[k];
    Json moved = Json::array();
    for (const MovedCell& m : st.moved) moved.push_back(m.cell);
    steps.push_back({{"op", std::string(to_string(st.op))},
                     {"start_s", replay.start_of(k)},
                     {"duration_s", replay.start_of(k + 1) - replay.start_of(k)},
                     {"base", site_json(st.base)},
                     {"from", site_json(st.from)},
                     {"to", site_json(st.to)},
                     {"moved", moved}});
  }
  return {{"format", "cellsat-export"}, {"version", 1},         {"problem", problem.name},
          {"planner", replay.plan().planner}, {"duration_s", replay.duration()}, {"steps", steps}};
}

std::uint32_t read_u32(const std::string& b, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(b[at + static_cast<std::size_t>(i)]);
  return v;
}
void put_u32(std::string& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<char>((v >> (8 * i)) & 0xffu));
}

// Rewrites the JSON chunk of assimp's .glb:
// - assimp 5.2's glTF2 exporter, when a scene has animations, omits a node translation
//   equal to (1, 1, 1) (it compares with the unit scale: assimp #5496), putting such a
//   cell at the origin: the translation is put back from the scene's own rest poses;
// - it writes each channel as an animation of its own (and an empty scale sampler per
//   channel): they become one animation `plan` of the channels that have keys;
// - the plan's steps are added as extras (top level and scene).
// Returns an empty string on success, else what is wrong with assimp's file.
std::string mend(std::string& glb, const std::map<std::string, Eigen::Vector3d>& rest, const Json& extras) {
  constexpr std::uint32_t kMagic = 0x46546C67u, kJson = 0x4E4F534Au;
  if (glb.size() < 20 || read_u32(glb, 0) != kMagic || read_u32(glb, 4) != 2) return "not a glTF 2 binary";
  const std::uint32_t json_length = read_u32(glb, 12);
  if (read_u32(glb, 16) != kJson || 20 + std::size_t{json_length} > glb.size()) return "no JSON chunk first";
  Json doc = Json::parse(glb.substr(20, json_length), nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return "its JSON chunk does not parse";

  for (Json& node : doc["nodes"]) {
    if (!node.contains("name") || node.contains("translation") || node.contains("matrix")) continue;
    const auto it = rest.find(node["name"].get<std::string>());
    if (it != rest.end() && !it->second.isZero(0))
      node["translation"] = {it->second.x(), it->second.y(), it->second.z()};
  }

  if (doc.contains("animations")) {
    Json merged = {{"name", kExportAnimationName}, {"channels", Json::array()}, {"samplers", Json::array()}};
    for (const Json& anim : doc["animations"])
      for (const Json& ch : anim["channels"]) {
        const Json& sampler = anim["samplers"].at(ch["sampler"].get<std::size_t>());
        if (!sampler.contains("input") || !sampler.contains("output")) continue;
        Json c = ch;
        c["sampler"] = merged["samplers"].size();
        merged["samplers"].push_back(sampler);
        merged["channels"].push_back(c);
      }
    doc["animations"] = Json::array({merged});
  }
  doc["extras"]["cellsat"] = extras;
  if (doc.contains("scenes"))
    for (Json& s : doc["scenes"]) s["extras"]["cellsat"] = extras;

  std::string text = doc.dump();
  while (text.size() % 4) text.push_back(' ');  // chunks are 4-byte aligned; JSON pads with spaces
  const std::string rest_chunks = glb.substr(20 + std::size_t{json_length});
  std::string out;
  put_u32(out, kMagic);
  put_u32(out, 2);
  put_u32(out, static_cast<std::uint32_t>(12 + 8 + text.size() + rest_chunks.size()));
  put_u32(out, static_cast<std::uint32_t>(text.size()));
  put_u32(out, kJson);
  out += text;
  out += rest_chunks;
  glb = std::move(out);
  return {};
}

GlbExport failure(GlbExport::Status status, std::string message) {
  GlbExport e;
  e.status = status;
  e.error.message = std::move(message);
  return e;
}

}  // namespace

GlbExport make_glb(const Problem& problem, const Plan& plan, const ArmModel& arm) {
  try {
    std::string why;
    const auto replay = PlanReplay::make(problem.initial, plan, arm, &why);
    if (!replay) return failure(GlbExport::Status::plan_does_not_replay, why);
    Built built = build_scene(*replay, problem.initial, arm);
    Assimp::Exporter exporter;
    const aiExportDataBlob* blob = exporter.ExportToBlob(built.scene.get(), "glb2");
    if (!blob) return failure(GlbExport::Status::exporter_failed, std::string("assimp: ") + exporter.GetErrorString());
    if (blob->next) return failure(GlbExport::Status::exporter_failed, "assimp wrote more than one file");
    GlbExport out;
    out.bytes.assign(static_cast<const char*>(blob->data), blob->size);
    if (std::string bad = mend(out.bytes, built.rest, plan_extras(problem, *replay)); !bad.empty())
      return failure(GlbExport::Status::exporter_failed, "assimp's file: " + bad);
    out.nodes = 1 + built.scene->mRootNode->mNumChildren;
    out.channels = built.channels;
    out.keys = built.keys;
    out.duration_s = replay->duration();
    return out;
  } catch (const std::exception& e) {
    return failure(GlbExport::Status::exporter_failed, e.what());
  }
}

GlbExport export_glb(const std::string& path, const Problem& problem, const Plan& plan, const ArmModel& arm) {
  GlbExport out = make_glb(problem, plan, arm);
  if (!out) return out;
  if (auto d = write_text_atomically(path, out.bytes, "export")) {
    out.status = GlbExport::Status::write_failed;
    out.error = *d;
  }
  out.bytes.clear();
  out.bytes.shrink_to_fit();
  return out;
}

}  // namespace cellsat::io
