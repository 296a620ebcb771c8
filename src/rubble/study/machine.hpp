#pragma once
/// \file
/// The machine of a scenario: geometry entries turned into walls and parts (copies,
/// motion, attachment, hinges), and what is measured on the parts (timeseries columns,
/// summary, the wall VTK frames with per-triangle wear).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rubble/io/scenario.hpp"
#include "rubble/sim/simulation.hpp"

namespace rubble {

/// Adds every geometry entry of `sc` to `sim`. Boxes and planes are fixed walls of the
/// world; every other entry (and each of its copies) is a part: a prescribed-motion part, a
/// hinged body, or attached to an earlier entry's part. Copy k of an entry with copies is
/// named "<name>.<k+1>". Turns wear on when the scenario asks for it.
void build_machine(Simulation& sim, const Scenario& sc);

/// An upper bound of the speed of any point of any machine part over the run [m/s], from the
/// motion laws (a hinged part: its carrier's laws at the part's own points; its swing
/// relative to the carrier is not bounded here).
double max_wall_speed(const Simulation& sim);
/// The same bound for part k alone (a hinged part: its carrier's motion at its own reach).
double part_max_speed(const Simulation& sim, std::size_t k);

/// The Verlet skin of a scenario that gives none [m]. A list build costs far more than a step
/// over the listed pairs, so a fast machine wants a skin its fastest particle takes about
/// kSkinBuildSteps steps to cross (builds are triggered at half the skin), while a list of
/// small particles grows with (r + skin)^3: the skin is 2 kSkinBuildSteps v_max dt, at most
/// kSkinMaxRadii times the smallest resolved radius `r_resolved` (fragments included), and never
/// below Simulation's default of 0.4 times the smallest initial or fed radius `r_min`, which a
/// slow scenario (a bed, a stand) keeps. docs/scenario.md gives the measurements behind it.
inline constexpr double kSkinBuildSteps = 20;
inline constexpr double kSkinMaxRadii = 3;
double scenario_skin(double r_min, double r_resolved, double v_max, double dt);

/// Values measured on the parts (all but the world), in part order, 9 or 10 per part:
/// fx fy fz [N] (force of the particles on the part); tx ty tz [N m] (their torque on the part
/// about its reference point: the pin of a hinged part, the axis point of the first rotate or
/// swing law of a driven part, the centre of its bounding box otherwise); for a part with an
/// axis (hinged: the pin axis; a rotate/swing law: that law's axis) the axial torque [N m],
/// the particles' torque about that axis, positive by the right-hand rule about the axis as
/// the scenario gives it (so a drive's power = -axial torque x rate); power [W]; energy [J];
/// angle [rad] (the hinge angle, 0 else).
std::vector<double> sample_parts(const Simulation& sim);
/// The length of a sample_parts() row.
std::size_t part_row_length(const Simulation& sim);
/// CSV header fragment for sample_parts(): ",<name>_fx_N,...", the same columns.
std::string part_columns_header(const Simulation& sim);
/// Summary per part: energy, mean and peak power, peak |torque| about the reference point,
/// for a part with an axis the mean and peak |axial torque|, peak force, wear.
/// `samples` holds the sample_parts() rows of the time series.
nlohmann::json parts_summary(const Simulation& sim, const std::vector<std::vector<double>>& samples);
/// Every part with triangles (the world's meshes too, as "world") as a binary STL at its
/// current pose: `<dir>/<part>_<frame>.stl`.
void write_part_stls(const std::string& dir, const Simulation& sim, std::uint64_t frame);

/// Wall geometry at its current pose: planes cut by the domain box, triangles with cell data
/// `wall` (element id), `part`, and with wear on `wear_volume_m3`, `wear_depth_m`,
/// `normal_energy_J`, `shear_energy_J`.
void write_walls_vtu(const std::string& path, const Simulation& sim, Vec3 domain_lo, Vec3 domain_hi);

} // namespace rubble
