#pragma once
/// \file
/// The simulation: particles, walls, materials, neighbour lists and the step loop.
/// `Simulation::step()` is the one place that shows the order of operations.
#include <array>
#include <cstring>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "rubble/contact/pair_params.hpp"
#include "rubble/contact/rolling.hpp"
#include "rubble/core/fixed_point.hpp"
#include "rubble/geometry/wall.hpp"
#include "rubble/materials/material.hpp"
#include "rubble/neighbor/neighbor_list.hpp"
#include "rubble/particles/particle_store.hpp"
#include "rubble/sim/part.hpp"
#include "rubble/sim/young_fragments.hpp"

namespace rubble {

struct ChunkKick;

class BinaryWriter;
class BinaryReader;
class Simulation;
class Comm;
struct DomainState;

/// A sub-model that acts between steps (breakage): called at the end of every step, after
/// the forces and the second half kick. It may add and remove particles; the lists are
/// rebuilt once, right after the hook returns, however many changed.
class StepHook {
public:
  virtual ~StepHook() = default;
  virtual void after_step(Simulation& sim) = 0;
};

/// The largest time step as a share of the smallest Rayleigh time (EDEM advises 20 % for dense,
/// 40 % for dilute systems); `run`, `check` and the set-up all test against it.
inline constexpr double kMaxRayleighFraction = 0.4;
/// The Verlet skin when a scenario gives none: 0.4 times the smallest radius.
inline double default_skin(double r_min) { return 0.4 * r_min; }

struct SimConfig {
  double dt = 1e-5;                  ///< fixed time step [s]
  Vec3 gravity{0, 0, -9.81};         ///< [m/s^2]
  double skin = 0;                   ///< Verlet skin [m]; 0: 0.4 x smallest radius
  RollingModel rolling = RollingModel::None;
  bool limit_damping = false;        ///< normal force never attractive (PairParams::limit_damping)
  bool force_dt = false;             ///< accept dt above 40 % of the Rayleigh time
  double max_rayleigh_fraction = kMaxRayleighFraction;
  int sort_every = 10;               ///< spatial sort every N-th list build; 0 = never
  bool list_updates = true;          ///< particles that come or go update the lists; false: a full build
  /// the displacement check's build renews only the particles that moved more than a quarter
  /// of the skin, while they are few (NeighborList::refresh_moved); false: every build is full
  bool partial_builds = true;
  /// a step without a list search moves only the walls the lists hold (place_walls); false:
  /// every moving wall at every step (the same bits, slower: a check)
  bool lazy_walls = true;
  std::size_t chunk_size = 2048;     ///< fixed force chunk (independent of thread count)
  /// Sums that do not depend on the order of their terms (core/fixed_point.hpp): every force,
  /// torque and energy a particle or part collects, and the diagnostics, are added in 128-bit
  /// fixed point, and a pair on one level of the grid is owned by its lower id (not index).
  /// Results then depend on neither the particles' numbering nor their chunks, threads or MPI
  /// ranks, only on the particles' states and ids. Off: double sums in a fixed order, bitwise
  /// the same for any thread count (and a little faster).
  bool exact_sums = false;
};

/// Rayleigh time of one material at its smallest particle:
/// T_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766) (Li et al. 2005; EDEM guide).
struct RayleighReport {
  std::string material;
  double r_min = 0;
  double t_rayleigh = 0;
};
double rayleigh_time(double radius, const Material& m);

/// Energies and counts for monitoring and tests. Sums have a fixed order.
struct Diagnostics {
  double kinetic = 0;       ///< translational + rotational [J]
  double gravitational = 0; ///< -m g.x [J]
  /// energy in all contact springs, normal (Hertz) and tangential (St |xi|^2 / 2), with the
  /// factors of young fragments' contacts (set_fragment_damping) [J]
  double elastic = 0;
  Vec3 momentum;            ///< total linear momentum [kg m/s]
  std::size_t contacts = 0; ///< particle-particle contacts with overlap
  std::size_t wall_contacts = 0;
  double max_overlap_ratio = 0; ///< max delta / R_min of the pair
};

class Simulation {
public:
  Simulation(MaterialTable materials, SimConfig cfg);

  ParticleStore& particles() { return ps_; }
  const ParticleStore& particles() const { return ps_; }
  const MaterialTable& materials() const { return mats_; }
  const SimConfig& config() const { return cfg_; }
  /// Sets the Verlet skin [m] before setup(): a scenario's default depends on its machine's
  /// speeds, known once the machine is built (scenario_skin). A checkpoint read later restores
  /// the skin it was written with.
  void set_skin(double skin);
  const NeighborList& neighbors() const { return nl_; }

  /// Adds a particle of a named material (density from the material). Safe at run time.
  /// In a distributed run every rank makes the same calls (a feeder, a breakage event): the
  /// rank whose region holds the position adds it, the others only advance the id counter, so
  /// that ids agree, and return NeighborList::kNone.
  Index add_particle(ParticleInit p, const std::string& material);
  Index add_particle(ParticleInit p);
  /// Removes a particle at run time; its contacts end, other ids and histories are kept.
  /// In a distributed run, only an owned particle (not a ghost), on its owner.
  void remove_particle(Index i);

  /// Infinite plane through `point` with `normal` pointing to the particle side.
  WallElementId add_plane(Vec3 point, Vec3 normal, const std::string& material);
  /// A two-sided triangle (a, b, c); `group` names the surface it belongs to (0: a new one).
  WallElementId add_triangle(Vec3 a, Vec3 b, Vec3 c, const std::string& material, std::uint32_t group = 0);
  /// A flat quadrilateral plate of two triangles (corners in order around the edge).
  /// Returns its surface group.
  std::uint32_t add_plate(const std::array<Vec3, 4>& corners, const std::string& material);
  /// A triangle mesh (e.g. from read_stl) as one surface, on machine part `part` (0: fixed).
  /// Vertices are welded (coordinates equal to 1e-9 of the mesh size) to find each edge's
  /// neighbour and each vertex's triangles. Returns its group.
  std::uint32_t add_mesh(const std::vector<std::array<Vec3, 3>>& triangles, const std::string& material,
                         std::uint32_t part = 0);
  /// A machine part with prescribed motion; meshes added with its index move with it.
  /// Geometry is given at the rest pose (t = 0 for laws that start at 0). Returns its index.
  std::uint32_t add_part(const std::string& name, std::vector<MotionLaw> motion);
  /// A hinged body (see HingeSpec): one rotational freedom about a pin on its carrier.
  std::uint32_t add_hinged_part(const std::string& name, HingeSpec hinge);
  /// Parts; index 0 is the fixed world.
  [[nodiscard]] const std::vector<Part>& parts() const { return parts_; }
  /// Turns on the energy audit: every step adds the energy all contacts dissipate (each law's
  /// dashpots and Coulomb sliding, ContactForces::dissipation, and the rolling resistance's
  /// work), in fixed chunk order. Over a run, drive work = change of the particles' kinetic,
  /// potential and elastic contact energy + dissipated().
  void enable_energy_audit() { audit_on_ = true; }
  /// Whether every pair of materials has the same contact parameters (the force loop's tiles
  /// then share one set instead of gathering each pair's).
  [[nodiscard]] bool pair_params_uniform() const { return pair_table_uniform_; }
  [[nodiscard]] bool energy_audit() const { return audit_on_; }
  /// Energy dissipated in contacts since the audit started [J].
  [[nodiscard]] double dissipated() const { return contact_work_; }
  /// Mechanical energy (kinetic, potential, contact springs) that the step hook's particle
  /// replacements took out of the particles since the audit started: the broken mothers'
  /// and the fines' energy less the fragments' (with their overlaps) [J]. With it, over a run,
  /// drive work = change of mechanical energy + dissipated() + replaced().
  [[nodiscard]] double replaced() const { return replaced_work_; }
  /// A step hook calls this before it adds or removes particles (once a step is enough):
  /// with the audit on, the mechanical energy is taken then and again after the lists are
  /// rebuilt, and replaced() gets the difference.
  void begin_replacement();
  /// Turns on per-triangle wear: accumulated normal and shear contact energy and Archard
  /// wear volume k |F_n| |v_t| dt with `archard` = k [1/Pa] (wear coefficient / hardness).
  void enable_wear(double archard);
  [[nodiscard]] bool wear_enabled() const { return wear_on_; }
  /// Per wall element (planes included; zero when wear is off).
  [[nodiscard]] const std::vector<TriangleWear>& wear() const { return wear_; }
  /// Box of planes with inward normals. `open` lists faces left out: xmin xmax ymin ymax
  /// zmin zmax (also "top" = zmax, "bottom" = zmin).
  void add_box(Vec3 lo, Vec3 hi, const std::string& material, const std::vector<std::string>& open = {});
  std::vector<WallElement>& walls() {
    sync_walls();
    return walls_;
  }
  [[nodiscard]] const std::vector<WallElement>& walls() const {
    sync_walls();
    return walls_;
  }
  /// Walls at the rest pose of their parts (as added).
  [[nodiscard]] const std::vector<WallElement>& rest_walls() const { return rest_; }
  /// The moving wall elements the last lazily placed step moved (place_walls); 0 before one.
  [[nodiscard]] std::size_t walls_in_use() const { return live_walls_.size(); }

  /// Validates the set-up (pairs, time step) and computes the initial forces.
  /// Throws InputError with both numbers when dt exceeds the Rayleigh limit.
  void setup();
  /// One velocity-Verlet step.
  void step() { step(false); }
  /// Runs n steps; calls `progress(step_done)` every `every` steps if given. Between two steps
  /// that nothing looks at (no step hook, no progress call, one process), the second half kick
  /// of one step and the first half kick and drift of the next are one pass over the particles
  /// instead of two (bitwise the same results: each particle gets the same operations in the
  /// same order). Between the steps of a run, the particles are then not at a full step.
  void run(std::size_t n, const std::function<void(std::size_t)>& progress = {}, std::size_t every = 0);

  [[nodiscard]] double time() const { return time_; }
  [[nodiscard]] std::size_t steps() const { return steps_; }
  [[nodiscard]] std::vector<RayleighReport> rayleigh() const;
  [[nodiscard]] Diagnostics diagnostics() const;
  /// Turns on the per-particle collision energy: each contact's energy -- the elastic normal
  /// energy plus the kinetic energy of the normal approach still to be absorbed (m* v_n^2/2
  /// while the bodies approach), plus C_t times the tangential elastic energy -- is split
  /// between its two bodies by compliance (1 - nu^2)/E. In an impact it is the impact energy
  /// from the first contact on; under slow compression it is the stored strain energy.
  /// `shear_fraction[m]` is C_t of material m. Read it with strain_energy() after a step.
  void enable_strain_energy(std::vector<double> shear_fraction);
  /// Elastic energy held by each particle in its contacts at the last force evaluation [J].
  [[nodiscard]] const double* strain_energy() const { return strain_.data(); }
  [[nodiscard]] bool strain_energy_enabled() const { return !shear_fraction_.empty(); }
  /// Young fragments of one breakage (same value of id field `family`, non-zero, born at
  /// `birth` less than `time` ago) meet through sibling_contact() with a spring scale that
  /// rises linearly from 1 - local_strength to 1 over `time`. Needs the strain energy on.
  /// `global_strength` g: every other contact of a fragment younger than `time` (with other
  /// particles, with walls) transmits 1 - g (1 - age / time) of its force and torques, on
  /// both bodies; the energies the breakage model reads are not scaled.
  void set_fragment_damping(std::size_t family_field, std::size_t birth_field, double time, double local_strength,
                            double global_strength = 0);
  /// Installs a sub-model called after every step (not owned; nullptr removes it).
  void set_step_hook(StepHook* hook) { hook_ = hook; }

  /// Writes everything needed to continue bit for bit: particles (forces included), walls,
  /// the list reference positions, the build counter and every contact history by id.
  /// Must be called between steps (not with particles added or removed since the last step).
  void save_state(BinaryWriter& w) const;
  /// Continues from save_state(): the simulation must have been built with the same
  /// materials, walls and configuration. Replaces all particles.
  void load_state(BinaryReader& r);
  /// What save_state() writes and load_state() reads, both ways in one function
  /// (rubble/io/archive.hpp); instantiated for Writer and Reader.
  template <class Archive> void serialize_state(Archive& ar);

  /// Seconds spent in each phase of step(), summed over the steps since time_phases(true)
  /// (benchmarks; off by default: eight clock readings a step).
  struct StepTimes {
    double drift = 0;  ///< first half kick and drift, with the displacement check
    double parts = 0;  ///< machine parts moved (and hinges drifted)
    double lists = 0;  ///< list builds and updates, wall-list rebuilds
    double forces = 0; ///< the force loop: pairs and walls, and the chunk kick (cross-chunk sums, second half kick, run()'s fused drift)
    double gather = 0; ///< after the force loop: the fused drift's displacements reduced
    double finish = 0; ///< part forces, hinges, drive work, wear, the audit's sums
    double hook = 0;   ///< the step hook (breakage) and the list update it causes
    std::size_t steps = 0;
  };
  void time_phases(bool on) {
    timing_ = on;
    times_ = {};
  }
  [[nodiscard]] const StepTimes& step_times() const { return times_; }
  /// The force loop's cost split into pair and wall contacts: seconds for `reps` evaluations
  /// of each alone at the current state (springs not advanced); the forces are then those of
  /// a full evaluation again (benchmarks).
  std::pair<double, double> time_force_parts(int reps);

  // ---- MPI domain decomposition (sim/distributed.cpp) ----
  /// Splits the run over the ranks of `comm`, before setup(): every rank must hold the same
  /// particles then (each read the same input); setup() keeps each rank's own, by recursive
  /// coordinate bisection, and from then on particles migrate and ghosts are exchanged at
  /// every list build. Turns exact sums on, which make results bitwise the same on any number
  /// of ranks. Particles must not be added or removed during a distributed run (feeders,
  /// breakage, sinks: not yet).
  /// `domain_lo`, `domain_hi` (optional): the box the particles live in. With it the
  /// bisection also weighs a coarse lattice of the box lightly, so that a run that starts with
  /// few particles or none (a feeder fills it) can still be split; the cuts follow the
  /// particles as they come.
  void distribute(Comm& comm, Vec3 domain_lo = {}, Vec3 domain_hi = {});
  [[nodiscard]] bool distributed() const { return dom_ != nullptr; }
  /// Whether index i holds a ghost: a copy of another rank's particle (never on one process).
  /// Particles added since the last list build come after the ghosts and are owned.
  [[nodiscard]] bool is_ghost(std::size_t i) const { return i >= ghost_begin_ && i < ghost_end_; }
  /// A particle of this rank in the system: neither a ghost nor removed (what sums over the
  /// system, sinks and breakage count here).
  [[nodiscard]] bool is_live(std::size_t i) const { return !is_ghost(i) && !ps_.removed(static_cast<Index>(i)); }
  /// This process writes the run's files: rank 0, or the only process.
  [[nodiscard]] bool root() const;
  [[nodiscard]] int ranks() const;
  // Collectives over the ranks: the identity on one process. Every rank calls them alike.
  [[nodiscard]] bool any_rank(bool v) const;
  [[nodiscard]] std::uint64_t sum_ranks(std::uint64_t v) const;
  void sum_ranks(std::span<std::uint64_t> v) const; ///< each element, in one reduction
  /// Every rank's bytes, in rank order: on every rank (MPI_Allgatherv), or with `everywhere`
  /// false on rank 0 only (MPI_Gatherv; the others get none).
  [[nodiscard]] std::vector<std::byte> gather_bytes(std::span<const std::byte> local, bool everywhere = true) const;
  /// Every rank's records of a trivially copyable type, in rank order (as gather_bytes).
  template <class T> [[nodiscard]] std::vector<T> gather_all(std::span<const T> local, bool everywhere = true) const {
    if (!dom_) return {local.begin(), local.end()};
    const std::vector<std::byte> b = gather_bytes(std::as_bytes(local), everywhere);
    std::vector<T> out(b.size() / sizeof(T));
    std::memcpy(out.data(), b.data(), out.size() * sizeof(T));
    return out;
  }
  /// Particles in the system (not removed), over all ranks.
  [[nodiscard]] std::uint64_t live_particles() const;
  /// Their mass, summed in a fixed order (exact sums: exactly, over ranks too) [kg].
  [[nodiscard]] double live_mass() const;
  struct Sphere {
    ParticleId id;
    Vec3 x;
    double r;
  };
  /// The live particles whose spheres reach into the box [lo, hi], of every rank, sorted by id
  /// (a collective when distributed): what a feeder must not overlap.
  [[nodiscard]] std::vector<Sphere> spheres_in_box(Vec3 lo, Vec3 hi) const;
  /// Every live particle of every rank with all its fields, sorted by id, in a new store (a
  /// collective when distributed): on rank 0 only (frames, final particles, checkpoints; the
  /// other ranks get an empty store), or with `everywhere` on every rank (measurements).
  [[nodiscard]] ParticleStore gathered_particles(bool everywhere = false) const;
  /// What a file of particles is written from: the store on one process; in a distributed run
  /// every rank's particles by id, gathered on rank 0 into `keep` (a collective; the other
  /// ranks get an empty store).
  const ParticleStore& output_particles(std::optional<ParticleStore>& keep) const;
  /// Particles this rank owns: indices [0, owned()); the rest of the store are ghosts.
  [[nodiscard]] std::size_t owned() const;
  /// What the exchanges cost this rank since the start.
  struct CommStats {
    std::size_t ghosts = 0;             ///< ghosts held after the last build
    std::size_t updates = 0;            ///< ghost updates (steps between builds)
    std::size_t migrated = 0;           ///< particles received as migrants
    std::size_t rebalances = 0;
    std::size_t ghost_bytes = 0, update_bytes = 0, migrated_bytes = 0; ///< sent
    double exchange_seconds = 0;        ///< in the exchanges (communication and packing)
  };
  [[nodiscard]] const CommStats& comm_stats() const;

  /// Total bytes held by particle and neighbour arrays.
  [[nodiscard]] std::size_t bytes() const { return ps_.bytes() + nl_.bytes(); }

private:
  void rebuild_pair_table();
  void rebuild_lists();
  /// The lists after particles came or went: an update where it suffices, else a build.
  void refresh_lists();
  /// The build the displacement check ordered as a partial one (NeighborList::refresh_moved),
  /// when it may be: false when a full build is due.
  bool refresh_moved_lists();
  void spatial_sort();
  /// The contact forces at the current positions (forces.cpp). `advance` false: evaluate only,
  /// the contacts' springs neither grow nor are written (the set-up's initial forces).
  enum class ForceParts { All, Pairs, Walls };
  /// With `kick`, each chunk's particles are integrated as soon as they are free (chunk_kick.hpp).
  void compute_forces(bool advance = true, ForceParts which = ForceParts::All, const ChunkKick* kick = nullptr);
  /// The per-particle arrays the force loop writes, at the store's size (before pointers to
  /// them are taken).
  void prepare_force_arrays();
  /// compute_forces(false, which) and the cross-chunk sums: the forces of the current state.
  void evaluate_forces(ForceParts which = ForceParts::All);
  [[nodiscard]] YoungFragments young_fragments() const;
  [[nodiscard]] double mechanical_energy() const;
  [[nodiscard]] NeighborConfig neighbor_config() const;
  void apply_permutation(std::span<const Index> perm);
  // MPI (distributed.cpp)
  void distribute_initial();
  void migrate_out();
  void migrate_in();
  void add_ghosts(LevelBase base);
  void update_ghosts();
  void import_migrant_history();
  /// A checkpoint read on every rank (all particles): each keeps its region's and builds its
  /// lists, with the checkpoint's histories (a checkpoint does not depend on the rank count).
  void restart_distributed(const std::vector<PairHistory>& pairs, const std::vector<WallHistory>& walls);
  /// Particles added or removed on any rank since the lists were built.
  [[nodiscard]] bool changes_pending() const;
  [[nodiscard]] bool owns_position(Vec3 x) const;
  /// Every rank's contact histories on rank 0, without duplicates (a pair across ranks is on both).
  void gather_history(std::vector<PairHistory>& pairs, std::vector<WallHistory>& walls) const;
  void reduce_exact(std::span<Fixed> v) const;
  [[nodiscard]] double reduce_max(double v) const;
  [[nodiscard]] std::uint64_t reduce_count(std::uint64_t v) const;
  // machine parts (parts.cpp)
  void move_parts(double t);               ///< poses at t, every wall moved there
  void pose_parts(double t);               ///< poses at t (parts and wall index), walls not moved
  /// Walls to their parts' poses: all of them, or only the moving elements the wall lists hold
  /// and their neighbours (a step without a list build reads no others; 15 % of a crusher's
  /// step went to placing every element). Bitwise the same placement either way.
  void place_walls(bool all) const;
  /// Every part's pose and whether it moves, as flat arrays (the force loop's and the wall
  /// filter's views: PartSums, WallPoses)
  void copy_part_states(std::vector<RigidState>& pose, std::vector<unsigned char>& moving) const;
  /// Every wall at its part's pose (after a step that placed only those in use).
  void sync_walls() const {
    if (walls_partial_) place_walls(true);
  }
  double part_displacement() const;        ///< largest motion of a part since its wall build
  static double part_moved(const Part& p); ///< bound on the motion of part p's surface since its wall build
  void mark_parts_built();
  /// The wall lists of the parts that moved more than a quarter of the skin since their last
  /// search searched again (the caller found one beyond half), every other part's entries
  /// kept; those parts' reference poses reset.
  void rebuild_moved_part_walls();
  /// Part forces summed, hinge accelerations; with `advance` also the hinges' second half
  /// kick, drive work and wear (false at setup, which only evaluates).
  void finish_parts_step(bool advance);
  void hinge_drift();                      ///< first half kick and drift of the hinge angles
  void ensure_wall_index();
  template <class Archive> void serialize_parts(Archive& ar); ///< the parts' part of serialize_state()

  MaterialTable mats_;
  SimConfig cfg_;
  ParticleStore ps_;
  // placed lazily (place_walls): walls_ is a cache of rest_ at the parts' poses
  mutable std::vector<WallElement> walls_;
  mutable bool walls_partial_ = false;          ///< some moving elements are not at their pose yet
  mutable std::vector<WallSlot> live_walls_;    ///< the moving elements the wall lists need
  mutable std::uint64_t live_walls_version_ = 0; ///< NeighborList::wall_list_version() of live_walls_
  std::vector<WallElement> rest_;        ///< walls at the rest pose of their part
  std::vector<Index> vtx_begin_, vtx_items_; ///< triangles around each welded vertex (CSR)
  std::vector<Part> parts_;
  bool any_moving_ = false;
  WallIndex wall_index_;
  bool wall_index_dirty_ = true;
  std::vector<Vec3> part_acc_;           ///< per (chunk, part): force, torque about the origin
  // exact_sums: the force loop's sums in fixed point (the gather rounds them to the arrays above)
  std::vector<FixedSums> xsums_;  ///< per particle
  std::vector<FixedVec3> xpart_acc_;
  std::vector<Fixed> xaudit_chunk_, xroll_loss_chunk_;
  std::vector<std::array<Fixed, 3>> xwear_; ///< exact_sums: per wall element, the step's wear sums
  std::size_t part_stride_ = 0;          ///< Vec3 per chunk in part_acc_ (padded: no shared cache line)
  std::vector<RigidState> part_pose_;    ///< force-loop copies
  std::vector<unsigned char> part_moving_;
  bool wear_on_ = false;
  bool audit_on_ = false;
  double contact_work_ = 0;
  double replaced_work_ = 0;
  bool replacing_ = false;               ///< begin_replacement() called this step
  double energy_before_replacement_ = 0;
  std::vector<double> audit_chunk_;
  double archard_ = 0;
  std::vector<double> wear_slot_;        ///< per wall pair: normal, shear energy, wear volume
  std::vector<TriangleWear> wear_;
  NeighborList nl_;
  std::vector<PairParams> pair_table_; // nmat x nmat
  bool pair_table_uniform_ = false;   // every entry bitwise the same (forces.cpp: the tiles then share one)
  std::vector<unsigned char> pair_defined_;
  std::size_t nmat_ = 0;
  std::vector<Index> to_last_build_; // current index -> index at the last list build
  std::vector<Index> moved_scratch_; // refresh_moved_lists: the particles to renew
  bool structure_changed_ = true;
  bool walls_changed_ = true; ///< walls or the list's configuration changed: the next refresh builds
  bool ready_ = false;
  /// run(): the last step's pass after the forces also made the next step's first half kick and
  /// drift, whose largest displacement since the list build (squared) is `drifted_disp2_`
  bool drifted_ = false;
  double drifted_disp2_ = 0;
  std::vector<double> disp2_chunk_; ///< the fused drift's largest squared displacement, per chunk
  std::vector<unsigned char> chunk_done_; ///< the force loop's evaluated chunks (with a chunk kick)
  std::vector<Vec3> force_scratch_;       ///< the force loop's per-thread chunk sums (forces.cpp, KickSchedule)
  std::vector<unsigned char> chunk_own_;  ///< chunks integrated from their thread's scratch
  std::vector<int> chunk_thread_, chunk_thread_next_; ///< the thread that took each chunk in the last step, and in this one (forces.cpp, ChunkAffinity)
  std::vector<unsigned char> chunk_taken_, chunk_kicked_; ///< this step's taken and integrated chunks
  int chunk_team_ = 0;                                ///< the team size chunk_thread_ is for
  void step(bool fuse_next);
  double time_ = 0;
  std::size_t steps_ = 0;
  WallElementId next_wall_id_ = 1;
  std::uint32_t next_group_ = 1;
  std::vector<double> shear_fraction_; ///< C_t per material; empty: no strain energy
  std::vector<double> strain_;         ///< per particle [J]
  std::vector<double> roll_mag_;       ///< per particle: cdt_edem's rolling torque magnitude this step [N m]
  std::vector<double> roll_loss_chunk_; ///< per chunk: rotational energy the implicit rolling friction took [J]
  StepHook* hook_ = nullptr;
  std::shared_ptr<DomainState> dom_; ///< MPI: this rank's share of the domain (null: one process)
  std::size_t ghost_begin_ = 0, ghost_end_ = 0; ///< MPI: the ghosts' indices
  bool timing_ = false;
  StepTimes times_;
  struct FragmentDamping {
    bool on = false;
    std::size_t family = 0, birth = 0;
    double time = 0, local = 1, global = 0;
  } fragment_damping_;
};

} // namespace rubble
