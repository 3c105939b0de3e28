// Placeholder: the arm model reader is being written.
#include "cellsat/io.hpp"
namespace cellsat::io {
Loaded<ArmModel> parse_arm_model(std::string_view, const std::string& file) {
  Loaded<ArmModel> out;
  out.error = {file, 0, 0, "arm model files are not read yet"};
  return out;
}
Loaded<ArmModel> load_arm_model(const std::string& path) { return parse_arm_model({}, path); }
}  // namespace cellsat::io
