#pragma once
/// \file
/// Parametric machine geometry: boxes, plates, cylinders and drum shells, the paper's pouring
/// stand and its gate, grates and slotted plates (screens), a hammer crusher's rotor and
/// hammers, jaw crusher plates. Each generator is a plain function of SI values returning a
/// TriangleMesh in its own local frame (documented with each); scenarios place it with a
/// MeshPlacement (stl.hpp). Closed solids are wound outward (right-handed vertex order gives
/// the outward normal), so mass_properties() applies to them; open surfaces say which side
/// their normals face. Every generator checks its arguments and throws ParameterError
/// naming the parameter (by its scenario name, generator_table.hpp) and the value.
#include <stdexcept>
#include <string>
#include <vector>

#include "rubble/core/error.hpp"
#include "rubble/core/vec3.hpp"
#include "rubble/geometry/stl.hpp"

namespace rubble {

/// A generator argument out of range; `parameter()` is its name, so a scenario can point at
/// the line that set it. The message reads "<generator>: <parameter> = <value> ...".
class ParameterError : public InputError {
public:
  ParameterError(std::string parameter, const std::string& message)
      : InputError(message), parameter_(std::move(parameter)) {}
  [[nodiscard]] const std::string& parameter() const { return parameter_; }

private:
  std::string parameter_;
};

/// Axis-aligned closed box of `size` (x, y, z) [m], centred on the origin, two triangles a
/// face, normals outward. `open` names faces left out: xmin xmax ymin ymax zmin zmax, also
/// top (= zmax) and bottom (= zmin), as the scenario's `box` type; with a face open the box
/// is a container (an open surface) whose normals still face outward.
TriangleMesh box(Vec3 size, const std::vector<std::string>& open = {});

/// Rectangle size_x x size_y [m] in the plane z = 0, centred on the origin, edges along x and
/// y, normal +z; divided into nx x ny equal cells of two triangles each (2 nx ny triangles).
TriangleMesh plate(double size_x, double size_y, int nx = 1, int ny = 1);

struct CylinderParams {
  double radius = 0;       ///< [m] of the circumscribed circle: the vertices lie on it
  double length = 0;       ///< [m] along the axis
  int segments = 32;       ///< sides of the polygon, >= 3
  bool bottom_cap = true;  ///< disc at z = -length/2
  bool top_cap = true;     ///< disc at z = +length/2
  bool inward = false;     ///< normals towards the axis: the inside of a drum shell
};

/// Prism over a regular `segments`-gon: axis along local z, origin at the middle of the axis
/// (z from -length/2 to +length/2), polygon vertices at angles 2 pi k / segments from +x.
/// The side has 2 segments triangles, each cap `segments` triangles fanned from its centre.
/// With both caps it is closed, of volume segments/2 r^2 sin(2 pi/segments) length.
/// Normals face outward, or towards the axis with `inward`.
TriangleMesh cylinder(const CylinderParams& p);

/// The two-box calibration stand of Doroszuk & Krol (2022, Minerals 12, 244, section 2.2,
/// Figure 4): material held in an upper box falls, once the gate is pulled, through an
/// opening in its floor into a lower box.
struct PouringStandParams {
  Vec3 upper_size;             ///< inner x, y, z of the upper box [m]
  Vec3 lower_size;             ///< inner x, y, z of the lower box [m]
  double drop_height = 0;      ///< height of the upper box's floor above the lower box's floor [m], >= lower_size.z
  double opening_x = 0;        ///< size of the rectangular opening along x [m]
  double opening_y = 0;        ///< size of the opening along y [m]
  double opening_offset_x = 0; ///< x of the opening's centre [m] (0: under the middle of the box)
};

/// Both boxes of the stand, open at the top, as one open surface with outward normals.
/// Frame: origin at the centre of the lower box's floor, z up. Lower box: x, y centred on the
/// origin, z from 0 to lower_size.z. Upper box: centred on the same vertical axis, z from
/// drop_height to drop_height + upper_size.z; its floor (at z = drop_height) has the opening,
/// centred at (opening_offset_x, 0), triangulated as the rectangles left between the lines
/// of the floor's and the opening's edges. The opening may reach the walls.
TriangleMesh pouring_stand(const PouringStandParams& p);

struct GateParams {
  double opening_x = 0, opening_y = 0, drop_height = 0, opening_offset_x = 0; ///< as PouringStandParams [m]
  double overlap = 0; ///< the gate is larger than the opening by this on every side [m]
};

/// The plate that closes the pouring stand's opening, in the stand's frame: the rectangle
/// (opening_x + 2 overlap) x (opening_y + 2 overlap) centred at (opening_offset_x, 0,
/// drop_height), normal -z (as the floor's), two triangles. With overlap 0 its edges are the
/// opening's edges and stand + gate have a whole floor. Give it its own motion to open.
TriangleMesh gate(const GateParams& p);

/// Parallel bars of a grate (bar screen).
struct GrateParams {
  double bar_width = 0;  ///< across the bars (x) [m]
  double bar_height = 0; ///< (z) [m]
  double length = 0;     ///< along the bars (y) [m]
  double gap = 0;        ///< clear gap between neighbouring bars [m]
  int count = 0;         ///< number of bars; 0: as many as fit in `width`
  double width = 0;      ///< total width to fill [m] (used when count = 0)
};

/// Closed cuboid bars, 12 triangles each, along y, side by side along x at pitch
/// bar_width + gap. Frame: centred on the origin in x and y, top faces in z = 0 (the
/// screening surface), bottoms at z = -bar_height. Give exactly one of count and width; from
/// width, the count is the largest n with n bar_width + (n - 1) gap <= width.
TriangleMesh grate(const GrateParams& p);

/// A plate with a regular array of rectangular slots (a punched screen).
struct SlottedPlateParams {
  double size_x = 0, size_y = 0; ///< plate [m]
  double slot_x = 0, slot_y = 0; ///< one slot [m]
  int slots_x = 1, slots_y = 1;  ///< slots along x and y
  double pitch_x = 0, pitch_y = 0; ///< centre-to-centre [m]; 0: size / slots (each slot in the middle of its cell)
};

/// The plate minus the slots in z = 0, centred on the origin, normal +z, slots centred as an
/// array on the origin. Triangulated without overlaps or T-junctions: the lines through all
/// plate and slot edges cut the plate into rectangles, each that is not a slot gives two
/// triangles, so the area is exactly size_x size_y - slots_x slots_y slot_x slot_y. The
/// slots must lie inside the plate and apart (pitch > slot).
TriangleMesh slotted_plate(const SlottedPlateParams& p);

/// Rotor of a hammer crusher: discs on a common axis with pins between them.
struct RotorParams {
  double disc_radius = 0;       ///< [m] (vertices on it)
  double disc_thickness = 0;    ///< [m]
  int disc_count = 0;           ///< >= 2
  double disc_spacing = 0;      ///< centre-to-centre distance of neighbouring discs [m], > disc_thickness
  double pin_circle_radius = 0; ///< distance of the pins' axes from the rotor axis [m]
  double pin_radius = 0;        ///< radius of a pin [m]
  int pins_per_disc = 0;        ///< pins around the axis in each gap between discs, >= 1
  double pin_phase = 0;         ///< angle of the first pin from +x [rad]
  int segments = 48;            ///< polygon sides of a disc
  int pin_segments = 16;        ///< polygon sides of a pin
};

/// Discs (closed cylinders, cylinder()) centred at z_i = (i - (disc_count - 1)/2)
/// disc_spacing, and in each gap between neighbouring discs pins_per_disc pins: closed
/// cylinders from one disc face to the next, axes parallel to z at pin_circle_radius, angles
/// pin_phase + 2 pi k / pins_per_disc. Frame: rotor axis along z, origin at its middle. The
/// parts touch but do not overlap, so the mesh is closed and mass_properties() gives the whole
/// rotor. The pins must lie on the discs' faces and apart.
TriangleMesh rotor(const RotorParams& p);

/// Axis points of the rotor's pins at the middle of each gap, where a hammer's pin centre
/// goes (hammer()): gap by gap from -z, in each gap pin by pin in angle. Checks as rotor().
std::vector<Vec3> rotor_pin_positions(const RotorParams& p);

/// Hammer blade: a closed cuboid (12 triangles, outward) of `length` (x) x `width` (y) x
/// `thickness` (z) [m]. Frame: origin at the pin centre, pin axis along z, the blade
/// extending along +x: x from -pin_offset to length - pin_offset, y and z centred. The pin
/// hole is not modelled. pin_offset (distance of the pin from the blade's end) lies in
/// (0, length).
TriangleMesh hammer(double length, double width, double thickness, double pin_offset);

/// Single-sided hammer (the paper's section 3.3 redesign): the hammer() outline with full
/// width only near the pin and along the striking face; over the outer part the trailing
/// side is cut away so that the blade keeps `keep` of the cuboid's volume (0.6: "the
/// remaining mass was 60 % of the initial mass"). Cross-section in x-y (extruded along z):
/// full width for x in [-pin_offset, neck - pin_offset], then only the band of the striking
/// face (`face` = +1: the +y face, -1: the -y face) out to the tip, its depth solved from
/// `keep`. Closed and outward like hammer(). Throws ParameterError when `keep` cannot be
/// reached with that neck (the band would be wider than the blade or empty).
TriangleMesh single_sided_hammer(double length, double width, double thickness, double pin_offset, double keep,
                                 double neck, int face);

enum class JawSide { Fixed, Moving };

/// One jaw of a jaw crusher.
struct JawPlateParams {
  double height = 0;      ///< vertical extent of the working face [m]
  double width = 0;       ///< along the crusher's width (y) [m]
  double angle = 0;       ///< of the face from the vertical [rad], in [0, pi/2)
  double gap = 0;         ///< outlet gap (closed-side setting) between the two jaws' faces [m]
  JawSide side = JawSide::Fixed;
  int teeth = 0;          ///< 0: flat face; else triangular teeth across the width
  double tooth_depth = 0; ///< depth of the teeth, normal to the face [m] (with teeth)
};

/// The working face of one jaw, an open surface with normals into the chamber. Frame: origin
/// at the middle of the outlet, z up, y along the width (face from -width/2 to width/2), x
/// across the chamber: the fixed jaw on the -x side, the moving jaw on +x. The face's bottom
/// edge (the outlet) is at z = 0, x = -gap/2 for the fixed jaw and +gap/2 for the moving one;
/// its top edge at z = height, x = -(gap/2 + height tan(angle)) or +(...). Two jaws of equal
/// parameters, one of each side, form a chamber symmetric about x = 0 with outlet `gap` at
/// z = 0 and nip angle 2 angle (a vertical fixed jaw: angle 0 on that side). With teeth, the
/// ridges run up the face; the tips lie on that face (so `gap` is tip to tip) and the valleys
/// tooth_depth behind it (shifted along x by tooth_depth / cos(angle)), width/teeth apart,
/// with valleys at both side edges. Two triangles per flank, two for a flat face.
TriangleMesh jaw_plate(const JawPlateParams& p);

/// Where the moving jaw's pivot would be, for the engine's motion: the middle of the face's
/// top edge, (s (gap/2 + height tan(angle)), 0, height) with s = +1 for the moving side, -1
/// for the fixed one; a swing jaw (single toggle) turns about the line through it parallel to
/// y. Checks as jaw_plate().
Vec3 jaw_pivot(const JawPlateParams& p);

} // namespace rubble
