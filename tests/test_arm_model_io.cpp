// The arm model reader (io.hpp: parse_arm_model, load_arm_model): data/arm/default.yaml
// is the built-in ArmModel{}, and every kind of bad input is rejected at its exact
// FILE:LINE:COL with a key phrase of the message.
#include <gtest/gtest.h>

#include <initializer_list>
#include <string>
#include <string_view>

#include "cellsat/io.hpp"

namespace {

using namespace cellsat;

const std::string kDefaultArm = std::string(CELLSAT_SOURCE_DIR) + "/data/arm/default.yaml";

// A valid arm file; line i is element i-1.
const std::string kValid =
    "format: cellsat-arm\n"                                  // 1
    "version: 1\n"                                           // 2
    "link_lengths: [1.0, 1.5, 1.5, 1.0]\n"                   // 3
    "link_width: 0.4\n"                                      // 4
    "joint_limits_deg: {roll: [-180, 180], pitch: [-150, 150]}\n"  // 5
    "approach: 0.2\n"                                        // 6
    "max_speed: 0.5\n"                                       // 7
    "max_accel: 0.5\n";                                      // 8

struct Pos {
  int line = 0, column = 0;
};

// The 1-based position of the first occurrence of `needle` in `text`.
Pos where(const std::string& text, std::string_view needle) {
  const std::size_t at = text.find(needle);
  if (at == std::string::npos) {
    ADD_FAILURE() << "'" << needle << "' is not in the text";
    return {};
  }
  Pos p{1, 1};
  for (std::size_t i = 0; i < at; ++i) {
    if (text[i] == '\n') {
      ++p.line;
      p.column = 1;
    } else {
      ++p.column;
    }
  }
  return p;
}

// kValid with `from` (which must occur) replaced by `to`.
std::string with(std::string_view from, std::string_view to, std::string text = kValid) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos) {
    ADD_FAILURE() << "'" << from << "' is not in the text";
    return text;
  }
  return text.replace(at, from.size(), to);
}

io::Loaded<ArmModel> parse(const std::string& text) { return io::parse_arm_model(text, "a.yaml"); }

testing::AssertionResult Rejected(const io::Loaded<ArmModel>& r, Pos p, std::string_view phrase,
                                  const std::string& file = "a.yaml") {
  if (r) return testing::AssertionFailure() << "accepted; wanted " << file << ":" << p.line << ":" << p.column << ": ..."
                                            << phrase;
  const io::Diagnostic& d = r.error;
  if (d.file != file || d.line != p.line || d.column != p.column || d.message.find(phrase) == std::string::npos)
    return testing::AssertionFailure() << "got      " << d.to_string() << "\nwanted   " << file << ":" << p.line << ":"
                                       << p.column << ": ..." << phrase << "...";
  return testing::AssertionSuccess() << d.to_string();
}

// Rejects `text`, pointing at the first occurrence of `at` in it.
testing::AssertionResult RejectedAt(const std::string& text, std::string_view at, std::string_view phrase) {
  return Rejected(parse(text), where(text, at), phrase);
}

void expect_equal(const ArmModel& a, const ArmModel& b) {
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(a.link_lengths[i], b.link_lengths[i]) << "L" << i + 1;
  EXPECT_EQ(a.link_width, b.link_width);
  for (int j = 0; j < 5; ++j) {
    EXPECT_EQ(a.lower[j], b.lower[j]) << "lower limit of θ" << j + 1;
    EXPECT_EQ(a.upper[j], b.upper[j]) << "upper limit of θ" << j + 1;
  }
  EXPECT_EQ(a.approach, b.approach);
  EXPECT_EQ(a.max_speed, b.max_speed);
  EXPECT_EQ(a.max_accel, b.max_accel);
}

}  // namespace

// ---- valid files ------------------------------------------------------------------------

TEST(ArmModelIo, DefaultFileIsTheBuiltInModel) {
  const io::Loaded<ArmModel> r = io::load_arm_model(kDefaultArm);
  ASSERT_TRUE(r) << r.error.to_string();
  expect_equal(*r, ArmModel{});
}

TEST(ArmModelIo, ParsedValidTextIsTheBuiltInModel) {
  const io::Loaded<ArmModel> r = parse(kValid);
  ASSERT_TRUE(r) << r.error.to_string();
  expect_equal(*r, ArmModel{});
}

// Other values land where they belong: roll limits on θ1 and θ5, pitch on θ2..θ4.
TEST(ArmModelIo, ValuesAndNumberForms) {
  const std::string text =
      "format: cellsat-arm\n"
      "version: 1\n"
      "link_lengths:\n"
      "  - 2\n"
      "  - +1.25\n"
      "  - .75\n"
      "  - 1e0\n"
      "link_width: 0.5\n"
      "joint_limits_deg:\n"
      "  pitch: [-90, 120.5]\n"
      "  roll: [-170, 170]\n"
      "approach: 2.5E-1\n"
      "max_speed: 1.\n"
      "max_accel: 3\n";
  const io::Loaded<ArmModel> r = parse(text);
  ASSERT_TRUE(r) << r.error.to_string();
  EXPECT_EQ(r->link_lengths[0], 2.0);
  EXPECT_EQ(r->link_lengths[1], 1.25);
  EXPECT_EQ(r->link_lengths[2], 0.75);
  EXPECT_EQ(r->link_lengths[3], 1.0);
  EXPECT_EQ(r->link_width, 0.5);
  EXPECT_EQ(r->lower[0], deg(-170));
  EXPECT_EQ(r->upper[4], deg(170));
  for (int j = 1; j <= 3; ++j) {
    EXPECT_EQ(r->lower[j], deg(-90));
    EXPECT_EQ(r->upper[j], deg(120.5));
  }
  EXPECT_EQ(r->approach, 0.25);
  EXPECT_EQ(r->max_speed, 1.0);
  EXPECT_EQ(r->max_accel, 3.0);
}

// ---- the file and its header -------------------------------------------------------------

TEST(ArmModelIo, UnreadableFile) {
  const io::Loaded<ArmModel> r = io::load_arm_model("/nonexistent/arm.yaml");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error.to_string(), "/nonexistent/arm.yaml: cannot read: No such file or directory");
}

TEST(ArmModelIo, NotAMapping) {
  EXPECT_TRUE(Rejected(parse(""), Pos{1, 1}, "arm model must be a mapping"));
  EXPECT_TRUE(Rejected(parse("- 1\n- 2\n"), Pos{1, 1}, "arm model must be a mapping with 'format: cellsat-arm', found a sequence"));
}

TEST(ArmModelIo, InvalidYaml) {
  EXPECT_TRUE(Rejected(parse(with("[1.0, 1.5, 1.5, 1.0]", "[1.0, 1.5, 1.5, 1.0")), Pos{4, 11}, "invalid YAML"));
}

TEST(ArmModelIo, WrongFormat) {
  const std::string text = with("cellsat-arm", "cellsat-catalog");
  EXPECT_TRUE(RejectedAt(text, "cellsat-catalog",
                         "expected format 'cellsat-arm', found 'cellsat-catalog': this is a catalog file"));
}

TEST(ArmModelIo, MissingFormatOrVersion) {
  EXPECT_TRUE(Rejected(parse(with("format: cellsat-arm\n", "")), Pos{1, 1}, "missing 'format' in arm model"));
  EXPECT_TRUE(Rejected(parse(with("version: 1\n", "")), Pos{1, 1}, "missing 'version' in arm model"));
}

TEST(ArmModelIo, WrongVersion) {
  const std::string two = with("version: 1", "version: 2");
  EXPECT_TRUE(RejectedAt(two, "2\n", "unsupported version 2 (this reader knows version 1 of cellsat-arm)"));
  const std::string real = with("version: 1", "version: 1.0");
  EXPECT_TRUE(RejectedAt(real, "1.0\nlink", "'version' must be the integer 1, found '1.0'"));
}

TEST(ArmModelIo, UnknownKeyWithSuggestion) {
  const std::string text = with("link_width:", "link_widht:");
  EXPECT_TRUE(RejectedAt(text, "link_widht", "unknown key 'link_widht' in arm model; did you mean 'link_width'?"));
  const std::string far = with("approach: 0.2\n", "approach: 0.2\ncolour: red\n");
  EXPECT_TRUE(RejectedAt(far, "colour", "unknown key 'colour' in arm model (known keys: format, version, link_lengths"));
  const std::string inner = with("roll:", "rol:");
  EXPECT_TRUE(RejectedAt(inner, "rol:", "unknown key 'rol' in 'joint_limits_deg'; did you mean 'roll'?"));
}

TEST(ArmModelIo, DuplicateKey) {
  const std::string text = with("max_accel: 0.5\n", "max_accel: 0.5\nmax_speed: 0.7\n");
  EXPECT_TRUE(RejectedAt(text, "max_speed: 0.7",
                         "duplicate key 'max_speed' in arm model (first at line 7, column 1)"));
  const std::string inner = with("pitch: [-150, 150]", "pitch: [-150, 150], roll: [0, 1]");
  EXPECT_TRUE(RejectedAt(inner, "roll: [0, 1]", "duplicate key 'roll' in 'joint_limits_deg'"));
}

TEST(ArmModelIo, MissingFields) {
  for (const char* line : {"link_lengths: [1.0, 1.5, 1.5, 1.0]\n", "link_width: 0.4\n",
                           "joint_limits_deg: {roll: [-180, 180], pitch: [-150, 150]}\n", "approach: 0.2\n",
                           "max_speed: 0.5\n", "max_accel: 0.5\n"}) {
    const std::string key = std::string(line).substr(0, std::string(line).find(':'));
    EXPECT_TRUE(Rejected(parse(with(line, "")), Pos{1, 1}, "missing '" + key + "' in arm model")) << key;
  }
  const std::string no_pitch = with("{roll: [-180, 180], pitch: [-150, 150]}", "{roll: [-180, 180]}");
  EXPECT_TRUE(RejectedAt(no_pitch, "{roll", "missing 'pitch' in 'joint_limits_deg' (the limits of θ2, θ3 and θ4"));
}

// ---- numbers ------------------------------------------------------------------------------

TEST(ArmModelIo, NumbersAreStrict) {
  const struct {
    const char* text;
    const char* phrase;
  } cases[] = {
      {"abc", "'approach' must be a finite decimal number, found 'abc'"},
      {"\"0.2\"", "'approach' must be a number, found the quoted string '0.2'"},
      {"'0.2'", "'approach' must be a number, found the quoted string '0.2'"},
      {".inf", "'approach' must be a finite decimal number, found '.inf'"},
      {".nan", "'approach' must be a finite decimal number, found '.nan'"},
      {"0x10", "'approach' must be a finite decimal number, found '0x10'"},
      {"1_000", "'approach' must be a finite decimal number, found '1_000'"},
      {"1e", "'approach' must be a finite decimal number, found '1e'"},
      {".", "'approach' must be a finite decimal number, found '.'"},
      {"1e999", "'approach' is 1e999, outside the range of a double"},
      {"[0.2]", "'approach' must be a number, found a sequence"},
      {"{a: 1}", "'approach' must be a number, found a mapping"},
  };
  for (const auto& c : cases) {
    const std::string text = with("approach: 0.2", std::string("approach: ") + c.text);
    EXPECT_TRUE(Rejected(parse(text), Pos{6, 11}, c.phrase)) << c.text;
  }
  // An empty value is reported at its key.
  EXPECT_TRUE(Rejected(parse(with("approach: 0.2", "approach:")), Pos{6, 1}, "'approach' must be a number, found nothing"));
}

// ---- fields -------------------------------------------------------------------------------

TEST(ArmModelIo, LinkLengthsNotFour) {
  EXPECT_TRUE(RejectedAt(with("[1.0, 1.5, 1.5, 1.0]", "[1.0, 1.5, 1.5]"), "[1.0",
                         "'link_lengths' must be four lengths [L1, L2, L3, L4], found 3 values"));
  EXPECT_TRUE(RejectedAt(with("[1.0, 1.5, 1.5, 1.0]", "4"), "4\n",
                         "'link_lengths' must be four lengths [L1, L2, L3, L4], found '4'"));
}

TEST(ArmModelIo, LinkLengthNotPositive) {
  EXPECT_TRUE(RejectedAt(with("1.5, 1.5, 1.0]", "1.5, -1.5, 1.0]"), "-1.5",
                         "L3 in 'link_lengths' must be positive, found -1.5"));
  EXPECT_TRUE(RejectedAt(with("[1.0,", "[0,"), "0,", "L1 in 'link_lengths' must be positive, found 0"));
  EXPECT_TRUE(RejectedAt(with("1.5, 1.0]", "1.5, x]"), "x]", "L4 in 'link_lengths' must be a finite decimal number, found 'x'"));
}

TEST(ArmModelIo, LinkWidth) {
  EXPECT_TRUE(RejectedAt(with("link_width: 0.4", "link_width: 0"), "0\n", "'link_width' must be positive, found 0"));
  EXPECT_TRUE(RejectedAt(with("link_width: 0.4", "link_width: 1.0"), "1.0\njoint",
                         "'link_width' 1.0 must be smaller than the shortest link (L1 = 1.0)"));
  const std::string short_link = with("link_width: 0.4", "link_width: 0.6", with("1.5, 1.0]", "0.5, 1.0]"));
  EXPECT_TRUE(RejectedAt(short_link, "0.6", "'link_width' 0.6 must be smaller than the shortest link (L3 = 0.5)"));
}

TEST(ArmModelIo, JointLimitsShape) {
  EXPECT_TRUE(RejectedAt(with("{roll: [-180, 180], pitch: [-150, 150]}", "[-180, 180]"), "[-180",
                         "'joint_limits_deg' must be a mapping {roll: [LO, HI], pitch: [LO, HI]}, found a sequence"));
  EXPECT_TRUE(RejectedAt(with("[-150, 150]", "[-150]"), "[-150]",
                         "'pitch' in 'joint_limits_deg' must be [LO, HI] in degrees (the limits of θ2, θ3 and θ4), "
                         "found 1 value"));
  EXPECT_TRUE(RejectedAt(with("[-180, 180]", "180"), "180,",
                         "'roll' in 'joint_limits_deg' must be [LO, HI] in degrees (the limits of θ1 and θ5), found '180'"));
  EXPECT_TRUE(RejectedAt(with("[-150, 150]", "[-150, \"150\"]"), "\"150\"",
                         "the upper pitch limit must be a number, found the quoted string '150'"));
}

TEST(ArmModelIo, JointLimitOrder) {
  EXPECT_TRUE(RejectedAt(with("[-150, 150]", "[150, -150]"), "[150",
                         "'pitch' in 'joint_limits_deg' must have LO < HI, found [150, -150]"));
  EXPECT_TRUE(RejectedAt(with("[-180, 180]", "[10, 10]"), "[10",
                         "'roll' in 'joint_limits_deg' must have LO < HI, found [10, 10]"));
}

TEST(ArmModelIo, JointLimitOutsideRange) {
  EXPECT_TRUE(RejectedAt(with("[-180, 180]", "[-180, 180.5]"), "180.5",
                         "the upper roll limit 180.5 is outside [-180, 180] degrees"));
  EXPECT_TRUE(RejectedAt(with("[-150, 150]", "[-200, 150]"), "-200",
                         "the lower pitch limit -200 is outside [-180, 180] degrees"));
}

TEST(ArmModelIo, ApproachSpeedAccelerationPositive) {
  EXPECT_TRUE(RejectedAt(with("approach: 0.2", "approach: 0"), "0\nmax_speed", "'approach' must be positive, found 0"));
  EXPECT_TRUE(RejectedAt(with("max_speed: 0.5", "max_speed: -0.5"), "-0.5", "'max_speed' must be positive, found -0.5"));
  EXPECT_TRUE(RejectedAt(with("max_accel: 0.5", "max_accel: -0.0"), "-0.0", "'max_accel' must be positive, found -0.0"));
}
