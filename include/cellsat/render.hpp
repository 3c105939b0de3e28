// Isometric SVG snapshots of a body and the arm (cellsat_plan render): every visible cell
// face as a polygon, coloured by type, drawn back to front. The text is computed here;
// writing it to a file is the caller's (io::write_text_atomically).
#pragma once

#include <array>
#include <string>
#include <string_view>

#include "cellsat/arm.hpp"
#include "cellsat/configuration.hpp"
#include "cellsat/replay.hpp"

namespace cellsat {

struct SvgOptions {
  double scale = 32.0;   // pixels per cell side
  double margin = 16.0;  // pixels around the drawing
  std::string title;     // a line of text above the drawing; empty: none
  bool legend = true;    // a key of the types in the body and their colours
  // Outline the cells the scene marks as carried (the payload of the step under way).
  bool highlight_carried = true;
  // Draw the types' functional meshes (nozzle, dish, panels) in front of their faces.
  bool meshes = true;
  // The corner the body is seen from: the signs of the view direction's x, y, z.
  std::array<int, 3> view{1, 1, 1};
};

// The body seen from the corner direction options.view, world +z up: cells at the
// scene's poses (scene.cells indexes body's cells; body gives their types and ids), faces
// shaded by their direction, a dark mark on each functional face and the type's mesh in
// front of it (options.meshes), faces between two cells that rest on the lattice left
// out. The arm's links are drawn when the scene has a posture (scene.base). Back-to-front
// order is exact between lattice cells and approximate (by the centre of each short
// piece) for the arm, the meshes' facets and cells in motion.
std::string render_svg(const Configuration& body, const Scene& scene, const ArmModel& arm,
                       const SvgOptions& options = {});

// The scene of a body at rest: cells where the body puts them; when the body names its
// arm sites, the arm docked at both in the posture (of the inverse-kinematics solutions
// within the limits) whose links pass through the fewest occupied positions. Not
// collision-checked: a picture of where the arm is, for a body without a plan.
Scene resting_scene(const Configuration& body, const ArmModel& arm);

// A type's fill colour "#rrggbb": fixed for the default catalog's names, derived from the
// name for any other, so that one type has one colour in every picture.
std::string type_colour(std::string_view type_name);

}  // namespace cellsat
