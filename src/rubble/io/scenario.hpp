#pragma once
/// \file
/// A whole study as data: the scenario file (YAML) parsed and fully validated into plain
/// typed structs before anything is built. docs/scenario.md documents every key.
#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "rubble/breakage/tavares.hpp"
#include "rubble/contact/rolling.hpp"
#include "rubble/core/vec3.hpp"
#include "rubble/geometry/motion.hpp"
#include "rubble/geometry/generator_table.hpp"
#include "rubble/materials/material.hpp"

namespace rubble {

/// A geometry entry as a hinged body (a free hammer): see HingeSpec.
struct HingeInput {
  bool enabled = false;
  std::string carrier;         ///< geometry entry the pin rides on ("": the fixed world)
  Vec3 pin, axis{0, 0, 1};
  double density = 0;          ///< mass properties from the (closed) mesh at this density ...
  double mass = 0;             ///< ... or given: mass, centroid and inertia about it
  Vec3 centroid;
  std::array<double, 6> inertia{}; ///< Ixx Iyy Izz Ixy Ixz Iyz about the centroid [kg m^2]
  double angle_min = -std::numeric_limits<double>::infinity();
  double angle_max = std::numeric_limits<double>::infinity();
  double stop_restitution = 0;
  double damping = 0; ///< viscous pin friction [N m s]
  double angle0 = 0, rate0 = 0;
};

/// Copies of an entry turned about an axis: copy k is rotated by 2 pi k / count.
struct CopiesInput {
  int count = 1;
  Vec3 axis{0, 0, 1}, point;
};

struct GeometrySpec {
  std::string name;
  std::string where;             ///< "file:line:col: geometry[k]", for errors found when it is built
  std::vector<MotionLaw> motion; ///< prescribed motion (laws applied in order)
  std::string attach;            ///< rigidly part of another entry (moves with it)
  HingeInput hinge;
  CopiesInput copies;
  std::string type; ///< "box", "plane", "plate", "triangle", "mesh" or "generator"
  std::string material;
  std::vector<Vec3> corners;     ///< plate: 4 corners in order; triangle: 3 vertices
  std::string file;              ///< mesh: STL or OBJ file (by extension)
  std::string generator;         ///< generator: its name (generator_table.hpp)
  GeneratorArgs parameters;      ///< generator: the parameters given, in SI
  double scale = 1;              ///< mesh, generator: scale at import (1e-3 for a file in mm)
  Vec3 rotate, translate;        ///< mesh, generator: rotation about x, y, z [rad], then translation [m]
  Vec3 min, max;                 ///< box
  std::vector<std::string> open; ///< box faces left open
  Vec3 point, normal;            ///< plane
};

struct SizeClass {
  double lower = 0, upper = 0; ///< sieve range [m]
  double fraction = 0;         ///< mass fraction of the feed
  double size = 0;             ///< diameter fed [m]; the class mean unless given
};

struct FeedSpec {
  std::string name;
  Vec3 region_min, region_max;  ///< insertion box
  double rate = 0;              ///< mass rate [kg/s]; 0: as fast as space allows
  double total_mass = 0;        ///< stop after this mass [kg]; 0: no limit
  double start = 0;             ///< [s]
  double stop = std::numeric_limits<double>::infinity(); ///< [s]
  double insert_every = 0.01;   ///< insertion interval [s]
  Vec3 velocity;                ///< initial velocity [m/s]
  int max_attempts = 40;        ///< placement tries per particle before the batch gives up
  std::vector<std::pair<std::string, double>> lithology; ///< material, mass fraction
  std::vector<SizeClass> size_classes;
};

struct SinkSpec {
  std::string name;
  bool plane = false; ///< `type: plane` (else `box`), read once at input
  Vec3 point, normal; ///< plane: removes particles whose centre is on the normal's side
  Vec3 min, max;      ///< box: removes particles whose centre is inside
};

/// A region of space for measurements: an axis-aligned box, or a cylinder given by the centre
/// of its base, its axis, radius and height.
struct RegionSpec {
  std::string type;      ///< "box" or "cylinder"
  Vec3 min, max;         ///< box
  Vec3 base, axis{0, 0, 1}; ///< cylinder: centre of the base, unit axis
  double radius = 0, height = 0;
  [[nodiscard]] bool contains(Vec3 x) const;
  [[nodiscard]] double volume() const;
};

/// What a calibration stand measures (`measure:` entries; docs/calibration.md).
struct MeasureSpec {
  std::string name;
  std::string type;        ///< region_mass | piston | rebound | onset | heap
  RegionSpec region;       ///< region_mass, heap
  std::string part;        ///< piston, onset: the geometry entry
  Vec3 direction{0, 0, -1}; ///< piston: unit direction of its stroke
  double range_lo = 0, range_hi = 0; ///< piston: displacement range of the stiffness fit [m]; heap: radial range of the slope fit [m]
  Vec3 point, normal{0, 0, 1}; ///< rebound: the plate's surface; heap: the floor the heap stands on
  double bin = 0;          ///< heap: width of the radial bins [m]; 0: the largest diameter in the region
  double still = 0.05;     ///< heap: particles faster than this [m/s] are not part of the surface
  double threshold = 1e-3; ///< onset: displacement on the part that counts as moving [m]
  double start = 0;        ///< onset: when the part starts to tilt; piston: the stroke's zero [s]
  bool end_run = false;    ///< onset: the run ends once the onset is found (what it measures is known then)
};

struct InitialParticlesSpec {
  std::string file;     ///< `id x y z radius [material [vx vy vz]]`, plain or gzip
  std::string material; ///< for lines without a material column
};

struct OutputSpec {
  double every = 0.01;            ///< output interval [s]
  double checkpoint_every = 0;    ///< [s]; 0: only on a signal and at the end
  bool vtk = true;                ///< particle and geometry VTK series
  bool plots = true;              ///< PNG plots at the end (python3-matplotlib)
  bool stl = false;               ///< every part as a binary STL at its pose, at every frame
  bool final_particles = false;   ///< final.xyz at the end: id x y z radius material vx vy vz, a particle file
  std::vector<std::string> fields; ///< extra particle fields in VTK output
  double wear_coefficient = -1;    ///< Archard k/H [1/Pa]; < 0: no wear output
};

struct AnalysisSpec {
  double stabilisation_interval = 0.5; ///< [s] (paper, section 3.3)
  int stabilisation_count = 5;
  double sieve_anchor = 1e-3;          ///< the sqrt(2) series passes through this size [m]
  std::string reference_psd;           ///< optional CSV (size_m, passing) drawn beside the product
};

struct BreakageSpec {
  bool enabled = false;
  std::vector<std::pair<std::string, breakage::TavaresParams>> materials; ///< breakable materials
  double min_fragment = 0; ///< smallest resolved fragment [m]; 0: each material's d_min
  bool log = false;        ///< breakage.csv with every event
  /// Age [s] after which a fragment may break again; < 0 (default): the global damping time
  /// of its material (Table 6: 0.5 s). docs/breakage.md, "Re-breakage of young fragments".
  double rebreak_after = -1;
};

struct Scenario {
  std::string name;
  std::string file;
  std::uint64_t seed = 1;
  MaterialTable materials;
  Vec3 domain_min, domain_max;
  Vec3 gravity{0, 0, -9.81};
  double dt = 0, end = 0;
  bool force_dt = false;
  RollingModel rolling = RollingModel::CdtEdem; // EDEM's standard form, as the paper's coefficients mean
  bool limit_damping = false; // contact.limit_damping: the normal force never attractive (PairParams)
  double skin = 0;
  bool list_updates = true; // contact.list_updates: false rebuilds every list when particles come or go
  bool partial_builds = true; // contact.partial_builds: false makes every displacement build a full one
  bool exact_sums = false;  // contact.exact_sums: order-independent sums (SimConfig::exact_sums)
  std::vector<GeometrySpec> geometry;
  std::vector<InitialParticlesSpec> particles;
  std::vector<FeedSpec> feed;
  std::vector<SinkSpec> sinks;
  OutputSpec output;
  AnalysisSpec analysis;
  BreakageSpec breakage;
  std::vector<MeasureSpec> measure;
};

/// The smallest resolved size of a material under the scenario's breakage [m]: min_fragment,
/// or the material's d_min; 0 without breakage or for an unbreakable material.
double resolved_size(const Scenario& sc, const std::string& material);

/// Whether a feed class of a lithology is fed as fines: with breakage, a class whose size is
/// below the resolved size goes to the fines ledger at its size and is never a particle (so
/// neither the Rayleigh check nor the cost counts it). One rule for `run` and `check`.
bool fed_as_fines(const Scenario& sc, const SizeClass& c, const std::string& material);

/// Reads and validates a scenario. `overrides` are `path.to.key=value` strings applied to the
/// file's tree before validation. Throws InputError naming file, line, column, key path and
/// what was expected.
Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides = {});

/// The same from YAML text; `label` names it in messages (relative paths resolve from the
/// current directory).
Scenario load_scenario_text(const std::string& text, const std::string& label,
                            const std::vector<std::string>& overrides = {});

/// Reads a material library file (keys `materials` and `interactions`) into `table`.
void load_material_library(const std::string& path, MaterialTable& table);

} // namespace rubble
