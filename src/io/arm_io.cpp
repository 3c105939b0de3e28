// Arm model files (DESIGN §4): the assembling cell's link lengths, cross-section, joint
// limits, docking approach and joint speed and acceleration bounds.
//
//   format: cellsat-arm
//   version: 1
//   link_lengths: [1.0, 1.5, 1.5, 1.0]
//   link_width: 0.4
//   joint_limits_deg: {roll: [-180, 180], pitch: [-150, 150]}
//   approach: 0.2
//   max_speed: 0.5
//   max_accel: 0.5
#include <charconv>
#include <system_error>

#include "yaml_reader.hpp"

namespace cellsat::io {

namespace detail {

namespace {

// A YAML 1.2 core-schema float, without .inf and .nan: [+-]?(D+(.D*)?|.D+)([eE][+-]?D+)?
bool real_syntax(std::string_view s) {
  std::size_t i = 0;
  auto digits = [&] {
    const std::size_t from = i;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i;
    return i - from;
  };
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  const std::size_t whole = digits();
  std::size_t fraction = 0;
  if (i < s.size() && s[i] == '.') {
    ++i;
    fraction = digits();
  }
  if (whole == 0 && fraction == 0) return false;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    if (digits() == 0) return false;
  }
  return i == s.size();
}

// A finite decimal number: an integer or a decimal fraction with an optional exponent
// (`1`, `-2.5`, `.5`, `1e-3`). Quoted scalars, `.inf`, `.nan`, `0x10`, `1_000` and values
// beyond the range of a double are errors.
double read_real(const Source& src, const YAML::Node& node, const YAML::Mark& mark, const std::string& what) {
  if (!node || !node.IsScalar()) fail(src, mark, what + " must be a number, found " + describe(node));
  const std::string& text = node.Scalar();
  if (node.Tag() == "!") fail(src, mark, what + " must be a number, found the quoted string '" + text + "'");
  if (!real_syntax(text)) fail(src, mark, what + " must be a finite decimal number, found '" + text + "'");
  const std::size_t skip = text[0] == '+' ? 1 : 0;  // from_chars takes no '+'
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data() + skip, text.data() + text.size(), v);
  if (ec == std::errc::result_out_of_range)
    fail(src, mark, what + " is " + text + ", outside the range of a double");
  if (ec != std::errc() || end != text.data() + text.size())
    fail(src, mark, what + " must be a finite decimal number, found '" + text + "'");
  return v;
}

double read_positive(const Source& src, const MapReader::Entry& e, const std::string& what) {
  const double v = read_real(src, e.value, e.value_mark(), what);
  if (!(v > 0.0)) fail(src, e.value_mark(), what + " must be positive, found " + e.value.Scalar());
  return v;
}

struct Range {
  double lo = 0.0, hi = 0.0;
};

// [LO, HI] in degrees, LO < HI, both within [-180, 180].
Range read_limits(const Source& src, const MapReader::Entry& e, const std::string& joints) {
  const YAML::Node& v = e.value;
  const std::string what = "'" + e.name + "' in 'joint_limits_deg'";
  if (!v.IsSequence() || v.size() != 2) {
    std::string found = describe(v);
    if (v.IsSequence()) found = std::to_string(v.size()) + (v.size() == 1 ? " value" : " values");
    fail(src, e.value_mark(), what + " must be [LO, HI] in degrees (the limits of " + joints + "), found " + found);
  }
  Range r;
  double* ends[2] = {&r.lo, &r.hi};
  static constexpr const char* kEnd[2] = {"lower", "upper"};
  for (std::size_t i = 0; i < 2; ++i) {
    const YAML::Node item = v[i];
    const YAML::Mark mark = item ? item.Mark() : e.value_mark();
    const std::string name = "the " + std::string(kEnd[i]) + " " + e.name + " limit";
    *ends[i] = read_real(src, item, mark, name);
    if (*ends[i] < -180.0 || *ends[i] > 180.0)
      fail(src, mark, name + " " + item.Scalar() + " is outside [-180, 180] degrees");
  }
  if (!(r.lo < r.hi))
    fail(src, e.value_mark(),
         what + " must have LO < HI, found [" + v[0].Scalar() + ", " + v[1].Scalar() + "]");
  return r;
}

ArmModel read_arm_model(const Source& src, const YAML::Node& root) {
  const MapReader top(src, root, "arm model", YAML::Mark(), "with 'format: cellsat-arm'");
  check_header(top, "cellsat-arm");
  top.check_keys(
      {"format", "version", "link_lengths", "link_width", "joint_limits_deg", "approach", "max_speed", "max_accel"});

  ArmModel arm;

  const MapReader::Entry& lengths = top.require("link_lengths", "(four lengths [L1, L2, L3, L4])");
  const YAML::Node& lv = lengths.value;
  if (!lv.IsSequence() || lv.size() != 4) {
    std::string found = describe(lv);
    if (lv.IsSequence()) found = std::to_string(lv.size()) + (lv.size() == 1 ? " value" : " values");
    fail(src, lengths.value_mark(), "'link_lengths' must be four lengths [L1, L2, L3, L4], found " + found);
  }
  std::size_t shortest = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    const YAML::Node item = lv[i];
    const YAML::Mark mark = item ? item.Mark() : lengths.value_mark();
    const std::string name = "L" + std::to_string(i + 1) + " in 'link_lengths'";
    arm.link_lengths[i] = read_real(src, item, mark, name);
    if (!(arm.link_lengths[i] > 0.0)) fail(src, mark, name + " must be positive, found " + item.Scalar());
    if (arm.link_lengths[i] < arm.link_lengths[shortest]) shortest = i;
  }

  const MapReader::Entry& width = top.require("link_width", "(the side of the links' square cross-section)");
  arm.link_width = read_positive(src, width, "'link_width'");
  if (!(arm.link_width < arm.link_lengths[shortest]))
    fail(src, width.value_mark(),
         "'link_width' " + width.value.Scalar() + " must be smaller than the shortest link (L" +
             std::to_string(shortest + 1) + " = " + lv[shortest].Scalar() + ")");

  const MapReader::Entry& limits =
      top.require("joint_limits_deg", "({roll: [LO, HI], pitch: [LO, HI]}, in degrees)");
  const MapReader lm(src, limits.value, "'joint_limits_deg'", limits.value_mark(),
                     "{roll: [LO, HI], pitch: [LO, HI]}");
  lm.check_keys({"roll", "pitch"});
  const Range roll = read_limits(src, lm.require("roll", "(the limits of θ1 and θ5, in degrees)"), "θ1 and θ5");
  const Range pitch =
      read_limits(src, lm.require("pitch", "(the limits of θ2, θ3 and θ4, in degrees)"), "θ2, θ3 and θ4");
  arm.lower << deg(roll.lo), deg(pitch.lo), deg(pitch.lo), deg(pitch.lo), deg(roll.lo);
  arm.upper << deg(roll.hi), deg(pitch.hi), deg(pitch.hi), deg(pitch.hi), deg(roll.hi);

  arm.approach = read_positive(src, top.require("approach", "(the separate and dock distance)"), "'approach'");
  arm.max_speed = read_positive(src, top.require("max_speed", "(rad/s, every joint)"), "'max_speed'");
  arm.max_accel = read_positive(src, top.require("max_accel", "(rad/s², every joint)"), "'max_accel'");
  return arm;
}

}  // namespace

}  // namespace detail

Loaded<ArmModel> parse_arm_model(std::string_view text, const std::string& file) {
  using namespace detail;
  return guarded<ArmModel>(file, [&] {
    const Source src{file, directory_of(file)};
    return read_arm_model(src, parse_document(text, src));
  });
}

Loaded<ArmModel> load_arm_model(const std::string& path) {
  using namespace detail;
  return guarded<ArmModel>(path, [&] {
    const FileText f = read_file(path);
    if (!f.text) fail_unreadable(path, f.error);
    const Source src{path, directory_of(path)};
    return read_arm_model(src, parse_document(*f.text, src));
  });
}

}  // namespace cellsat::io
