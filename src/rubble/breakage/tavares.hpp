#pragma once
/// \file
/// The pure mathematics of the Tavares breakage model (Tavares & King 1998; Tavares 2009;
/// Tavares et al. 2021), as the seed paper uses it: Doroszuk & Król, Minerals 2022, 12, 244,
/// section 2.3, eqs 1-6 and Table 6. No engine state lives here: every function is a pure
/// function of its arguments, and every random number comes from rubble::CounterRng keyed
/// by (seed, stream) with the counter equal to an event index, so results never depend on
/// the thread or rank that asks.
///
/// Units. SI inside: specific energies in J/kg, sizes in metres, absolute energies in J.
/// Table 6 gives d0 and d_min in mm and A in percent; TavaresParams::paper() converts them
/// (0.218 mm -> 0.218e-3 m, 33.9 % -> 0.339). Eq 3 uses only the ratio d0/d, so the unit of
/// size cancels there as long as d0 and d share one (both metres here).
///
/// Sources consulted (public pages; no text copied). The stored copies of these pages stop
/// before their formulas, so they confirm the model's structure and terms, not the t10 form:
///  * Altair EDEM help, "Tavares UFRJ Breakage Model":
///    https://help.altair.com/edem/topics/creator_tree_physics/the_tavares_ufrj_breakage_model_r.htm
///    and https://2022.help.altair.com/2022/EDEM/Creator/Physics/Additional_Models/Tavares_Breakage_Model.htm
///    (damage accumulation after Tavares 2002/2009; impact energy split between the bodies
///    by their stiffnesses; instantaneous replacement by a family of spheres; mass kept).
///  * Rocky DEM white paper on breakage models, https://resources.randsim.com/i/1481018/3
///    (Tavares model: upper-truncated log-normal distribution of the specific fracture
///    energy; progeny by Gaudin-Schumann or incomplete-beta size distributions fitted to t10).
///  * Ansys Rocky technical manual, breakage models,
///    https://ansyshelp.ansys.com/public/Views/Secured/corp/v242/en/dem_tec/bm.html
///  * JKMRC t10 concept and the t_n family (n = 2, 4, 10, 25, 50, 75), with the drop-weight
///    specific energy E_cs in kWh/t: Ouchterlony et al., Rock Mech. Rock Eng. (2018),
///    https://link.springer.com/doi/10.1007/s00603-018-1458-5
///  * Tino, Barrios & Tavares, Chem. Eng. Technol. 48 (2025) e70082 (Tavares model in Rocky
///    for an iron ore), https://doi.org/10.1002/ceat.70082
/// Not found in the stored corpora (searched again for docs/breakage.md): the text of Tavares
/// et al. 2021 (Powder Technol. 392, "An effective sphere-based model for breakage simulation
/// in DEM"), Tavares & Carvalho 2009, Carvalho & Tavares 2013, the EDEM parameter list of the
/// model, and any published table of the incomplete-beta t-family parameters alpha_n, beta_n.
/// What depends on them is said where it is used (TavaresParams::t10_form, tn_alpha).
#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include "rubble/core/random.hpp"
#include "rubble/core/vec3.hpp"

namespace rubble::breakage {

/// Which breakage-index relation eq 6 is (all give t10 as a fraction 0..1, A a fraction).
enum class T10Form {
  /// t10 = A [1 - exp(-b e)], e the specific impact energy [J/kg], b in kg/J. This is the
  /// JKMRC relation t10 = A [1 - exp(-b E_cs)] written in SI (E_cs in kWh/t in the JK
  /// literature; 1 kWh/t = 3600 J/kg, so b [kg/J] = b_JK [t/kWh] / 3600).
  Specific,
  /// t10 = A [1 - exp(-b e / E_f)] with E_f the particle's current fracture energy, as eq 6
  /// is printed in the seed paper; b dimensionless.
  Relative,
  /// t10 = A [1 - exp(-b' e / E_50)] with E_50 the median fracture energy of the mother's
  /// size (eq 3); b' dimensionless. The form of the UFRJ / Tavares model (Tavares & Carvalho
  /// 2009; Carvalho & Tavares 2013, the seed paper's source [36] for Table 6). Default.
  RelativeE50,
};

/// Which t_n(t10) family gives the progeny size distribution.
enum class TFamily {
  /// t_n = I_{t10}(alpha_n, beta_n), the regularised incomplete beta function (King 2001;
  /// used by Tavares and in EDEM/Rocky), t10 and t_n as fractions. Default.
  IncompleteBeta,
  /// t_n = 1 - (1 - t10)^(9/(n-1)): a one-parameter closed form (t_10 = t10 for n = 10).
  /// It equals IncompleteBeta with alpha_n = 1, beta_n = 9/(n-1), because
  /// I_x(1, b) = 1 - (1-x)^b exactly.
  ClosedForm,
};

/// The sizes of the t-family, d_mother / n, in the order tn_curve() returns them.
inline constexpr std::array<double, 6> kTnSizes = {2, 4, 10, 25, 50, 75};
/// The sizes of the t-family other than n = 10 (t_10 is t10 itself), the order of
/// TavaresParams::tn_alpha / tn_beta.
inline constexpr std::array<double, 5> kTnFitSizes = {2, 4, 25, 50, 75};

/// Stream tags of the CounterRng draws this module makes. Draw j of an event uses stream
/// tag + j and counter = the event index, so streams [tag, tag + 2^32) are reserved; the
/// engine must key its own draws with other streams (or another seed).
inline constexpr std::uint64_t kProgenyStream = 0x7461766100000000ULL; // "tava"
inline constexpr std::uint64_t kPackStream = 0x7061636b00000000ULL;    // "pack"

/// Parameters of the Tavares model for one material. SI units throughout.
struct TavaresParams {
  /// gamma: damage accumulation constant of eq 5 [-].
  double gamma = 5;
  /// E_inf: the large-size limit of the median specific fracture energy in eq 3 [J/kg].
  double e_inf = 0;
  /// d0: characteristic size of eq 3 [m] (Table 6 gives mm).
  double d0 = 0;
  /// phi: exponent of eq 3 [-].
  double phi = 1.2;
  /// sigma: standard deviation of ln E* in eq 1 [-].
  double sigma = 0.3;
  /// A: the largest t10 of eq 6, as a FRACTION 0..1 (Table 6's 33.9 % is 0.339).
  double A = 0.3;
  /// b of eq 6. Its unit follows t10_form: dimensionless for Relative / RelativeE50 (Table
  /// 6 lists it as [-]), kg/J for Specific.
  double b = 0.02;
  /// d_min: particles below this size do not break [m] (Table 6: 3 mm).
  double d_min = 0;
  /// E_min: collisions that give a particle less than this energy are ignored for damage
  /// and breakage; an ABSOLUTE energy [J], as Table 6 gives it (1e-3 J).
  double e_min = 0;
  /// C_t: fraction of the tangential (shear) collision energy that counts toward breakage,
  /// see effective_collision_energy() [-].
  double c_t = 0;
  /// E_max / E_50 of eqs 1-2 ("truncation ratio", Table 6: 100): E_max = ratio x E_50(d).
  double truncation_ratio = 100;
  /// k_p / k_st of eq 3: stiffness of the particle over that of the steel of the test that
  /// measured E_inf. A spring-in-series split of the measured energy: the particle gets
  /// 1/(1 + k_p/k_st) of it. Table 6 gives no value; see paper().
  double kp_kst = 0;
  /// Global damping time: how long after a replacement the forces on the new fragments
  /// are damped [s] (Table 6: 0.5 s). Used by the engine, not here.
  double global_damping_time = 0.5;
  /// Global damping strength as a FRACTION 0..1 of the total contact force on a fragment
  /// (Table 6: "0.5", heading "percentage of total contact force [%]"). Read as 0.5 = 50 %:
  /// the damping exists to stop overlapping fragments from flying apart, and a 0.5 %
  /// change of the contact force could not do that. Whether the engine then keeps 50 % of
  /// the force or removes 50 % of it, the multiplier is 0.5 either way. A young
  /// fragment's contacts with non-siblings transmit 1 - strength (1 - age / damping time) of
  /// their force (docs/breakage.md, "Damping parameters").
  double global_damping_strength = 0.5;
  /// Local damping strength (Table 6: 1, "fraction of overlap between fragments"), a
  /// fraction 0..1 used by the engine when it resolves fragment-fragment overlaps.
  double local_damping_strength = 1;
  /// Which relation eq 6 is. Default RelativeE50; the evidence is in the .cpp beside t10().
  T10Form t10_form = T10Form::RelativeE50;
  /// Which t-family gives the progeny sizes.
  TFamily t_family = TFamily::IncompleteBeta;
  /// alpha_n, beta_n of t_n = I_{t10}(alpha_n, beta_n) for n = 2, 4, 25, 50, 75 (kTnFitSizes).
  /// No citable published table of these could be found (see the file comment and
  /// docs/breakage.md, "t-family parameters"), so the defaults are alpha_n = 1,
  /// beta_n = 9/(n-1): the incomplete-beta member that is exactly the ClosedForm family, not a
  /// fit to any rock. Set the values fitted to the material's breakage tests (scenario keys
  /// tn_alpha, tn_beta per material).
  std::array<double, 5> tn_alpha = {1, 1, 1, 1, 1};
  std::array<double, 5> tn_beta = {9.0, 3.0, 0.375, 9.0 / 49.0, 9.0 / 74.0};
  /// The most fragments one replacement makes (resolved spheres); the rest of the mass
  /// becomes fines, smallest sizes first. Not in the paper: a cost knob of the engine.
  int max_progeny = 100;

  /// Table 6 of the seed paper for "sandstone", "shale" or "dolomite" (case-insensitive),
  /// converted to SI. Throws rubble::InputError for any other name.
  /// k_p/k_st is not in Table 6: it is set to 0 (E_50 = E_inf [1 + (d0/d)^phi]). The
  /// ratio of the Hertz stiffnesses E/(1-nu^2) of the paper's Table 4 rock moduli
  /// (4.35e7-1.38e8 Pa) to Hadfield steel (210 GPa, nu 0.3) is 2e-4 to 7e-4, which would
  /// change E_50 by less than 0.07 %.
  static TavaresParams paper(std::string_view rock);
};

/// Throws rubble::InputError naming the first field out of range. Call once at set-up; the
/// functions below do not re-check the parameters in their hot paths.
void validate(const TavaresParams& p);

/// Effective collision energy that eq 5 and eq 6 see: the normal part plus C_t of the
/// tangential part (the paper: "a combination of normal energy and tangential energy").
/// Units of the inputs (J or J/kg) are kept.
double effective_collision_energy(const TavaresParams& p, double e_normal, double e_tangential);

/// Eq 3: median specific fracture energy E_50 [J/kg] of particles of size d [m]:
/// E_50 = E_inf / (1 + k_p/k_st) [1 + (d0/d)^phi].
double median_fracture_energy(const TavaresParams& p, double d);

/// Upper limit of the fracture energy distribution [J/kg]: E_max = truncation_ratio E_50(d).
double max_fracture_energy(const TavaresParams& p, double d);

/// Eqs 1-2: P(E) = 1/2 [1 + erf((ln E* - ln E_50)/(sqrt(2) sigma))], E* = E_max E/(E_max - E):
/// the probability that a particle of size d has specific fracture energy <= E [J/kg].
/// E_50 is the median of E* (Tavares & King 1998), so P = 1/2 at
/// E = E_max E_50 / (E_max + E_50) (= 0.990 E_50 for the ratio 100); see
/// median_of_fracture_energy(). 0 for E <= 0, 1 for E >= E_max.
double fracture_energy_cdf(const TavaresParams& p, double d, double E);

/// The median of E itself (not of E*): E_max E_50 / (E_max + E_50) [J/kg].
double median_of_fracture_energy(const TavaresParams& p, double d);

/// Exact inverse of fracture_energy_cdf for u in (0,1): E* = E_50 exp(sigma sqrt(2)
/// erf^-1(2u - 1)) (erfc^-1 in the tails for precision), E = E_max E*/(E_max + E*).
/// Always 0 < E < E_max. Throws std::invalid_argument for u outside (0,1).
double sample_fracture_energy(const TavaresParams& p, double d, double u);

/// A uniform in (0,1) (never 0, never 1) for counter `index`: CounterRng's 53-bit value k
/// mapped to (k + 1/2) 2^-53.
double uniform_open(const CounterRng& rng, std::uint64_t index);

/// Eq 5: the damage D in [0,1] that one collision of energy ratio e_ratio = (effective
/// collision energy)/(current fracture energy) < 1 causes, the root of
/// D = [(2 gamma / (2 gamma - 5 D + 5)) e_ratio]^(2 gamma / 5). The ratio is the same
/// whether both energies are absolute [J] or specific [J/kg] of the same particle.
/// For 0 < e_ratio < 1 the root in (0,1) is unique (D minus the right side is concave,
/// negative at 0 and positive at 1), solved by TOMS 748 on [0,1] to full precision.
/// e_ratio -> 0: D ~ (2 gamma e_ratio / (2 gamma + 5))^(2 gamma/5) -> 0. e_ratio -> 1:
/// D -> 1 like 1 - O(sqrt(1 - e_ratio)) (D = 1 is a tangential root at e_ratio = 1).
/// Returns 0 for e_ratio <= 0 and 1 for e_ratio >= 1 (the particle breaks).
double damage(double gamma, double e_ratio);

/// Eq 4: E_f' = E_f (1 - D).
double weakened_fracture_energy(double ef, double D);

/// Eq 6 in params.t10_form, as a fraction 0..A. e_specific: effective specific impact
/// energy [J/kg]; ef_specific: the particle's current specific fracture energy [J/kg]
/// (used by Relative only); e50: the median fracture energy of its size [J/kg] (used by
/// RelativeE50 only). 0 for e_specific <= 0.
double t10(const TavaresParams& p, double e_specific, double ef_specific, double e50);

/// t_n for n = 2, 4, 10, 25, 50, 75 (kTnSizes): the mass fraction of progeny passing
/// d_mother / n, for t10 a fraction in [0,1], in params.t_family. t_10 is t10 itself.
std::vector<double> tn_curve(const TavaresParams& p, double t10);

/// The cumulative mass fraction passing P(x) of the progeny of one breakage, x = d/d_mother:
/// P(1) = 1, non-decreasing, P -> 0 as x -> 0.
/// Between the t_n points (x = 1/75 ... 1/2, and P(1) = 1) P is linear in ln x; below
/// x = 1/75 it is the power law t_75 (75 x)^m through t_75 and t_50 (Schuhmann slope
/// m = ln(t_50/t_75)/ln 1.5, at least 0.1 so that P -> 0; P = 0 there if t_75 = 0).
/// t_n that a material's alpha/beta
/// make non-monotone in n are replaced by their running maximum from the fine end.
class ProgenyCurve {
public:
  ProgenyCurve(const TavaresParams& p, double t10);
  /// P(x); 0 for x <= 0, 1 for x >= 1.
  [[nodiscard]] double passing(double x) const;
  /// The smallest x with P(x) >= q (0 for q <= 0, 1 for q >= 1).
  [[nodiscard]] double size_at(double q) const;
  /// G(x) = integral from x to 1 of P'(y) y^-3 dy: the expected number of fragments larger
  /// than x per mother of mass rho pi d^3/6 (a fragment of size ratio y weighs y^3 of it).
  [[nodiscard]] double number_above(double x) const;
  /// The smallest x with G(x) <= g (1 for g <= 0; 0 if g exceeds G(0+)).
  [[nodiscard]] double size_at_number(double g) const;

private:
  static constexpr int kKnots = 7; // x = 1/75, 1/50, 1/25, 1/10, 1/4, 1/2, 1
  std::array<double, kKnots> x_{};  // knot sizes, ascending
  std::array<double, kKnots> lx_{}; // ln x
  std::array<double, kKnots> P_{};  // P at the knots
  std::array<double, kKnots> G_{};  // G at the knots
  std::array<double, kKnots - 1> s_{}; // dP / d ln x on each segment
  double m_ = 1;                    // tail exponent below x_[0]
  [[nodiscard]] double tail_integral(double x) const; // integral from x to x_[0] of P' y^-3
};

/// progeny_passing(p, t10, x) = ProgenyCurve(p, t10).passing(x).
double progeny_passing(const TavaresParams& p, double t10, double x);

/// The fragments of one breakage.
struct Progeny {
  /// Resolved fragment diameters [m], largest first, each in [d_resolved_min, d_mother].
  std::vector<double> diameters;
  /// Mass [kg] of everything not resolved (the paper's "dummy particles").
  double fines_mass = 0;
  /// A representative size of the fines [m]: the mass median of the t-curve below the
  /// size at which fragment generation stopped (d_resolved_min, or the ceiling left when
  /// max_progeny stopped it); where the curve has no mass below that size (only the
  /// remainder rule or rounding made fines), the diameter of one sphere of the fines' mass,
  /// at most d_mother. 0 when there are no fines.
  double fines_diameter = 0;
  /// The size [m] below which the fines follow the progeny curve (where fragment generation
  /// stopped); 0 when the curve has no mass there and the fines are one lump at
  /// fines_diameter. The fines ledger spreads the fines along the curve below it.
  double fines_ceiling = 0;
};

/// Replaces a mother of diameter D [m] and mass M [kg] by fragments of density rho
/// [kg/m^3] following ProgenyCurve(p, t10), for one breakage event (seed, event).
///
/// Exact mass: sum of rho pi d^3/6 over the fragments + fines_mass == M (to rounding; the
/// fines take the remainder). No fragment is larger than the mother or smaller than
/// d_resolved_min; at most p.max_progeny fragments.
///
/// Method (sequential band sampling, exact in expectation): fragments are made from the
/// largest down. With the budget L (mass not yet given out) and the ceiling c (largest size
/// still allowed), the band (s, c] is chosen so that it holds exactly one fragment in
/// expectation when the rest of the budget follows the curve below c, i.e.
/// G(s) - G(c) = P(c) rho pi D^3 / (6 L); one fragment is drawn in it by inverse-CDF
/// sampling of the number density P'(x)/x^3 (counter = event); then L -= its mass and
/// c = s. By induction the expected mass passing any size x >= x_lo is M P(x) exactly,
/// except where a large fragment leaves less mass than one fragment of the next band's
/// top size s: then, with probability 1 - P(c_fill)/P(s) (c_fill the size the rest can
/// fill), the rest becomes one piece of size c_fill, else it follows the curve below
/// c_fill. That keeps the expectation exact below c_fill and moves the mass meant for
/// (c_fill, s] down to c_fill: measured over 20000-40000 mothers (100 mm), passing at d/2
/// is 0.8656 for a target 0.8658 (t10 = 20 %: no bias detectable, |z| < 0.4 at all t_n),
/// 0.3713 for 0.3698 (t10 = 5 %; t4 and finer unbiased) and 0.0945 for 0.0865 (t10 = 1 %;
/// t4 0.0300 for 0.0297). At the resolution limit the last band holds
/// fewer than one expected fragment: it gets one with that probability, and what is left
/// is fines. When max_progeny fragments exist, the rest (all smaller than the last band)
/// becomes fines: overflow takes the smallest sizes first and leaves the coarse end of the
/// distribution untouched. If the curve has no mass left below the ceiling (P(c) = 0),
/// the remaining budget becomes one fragment of the size it fills (or fines if that is
/// below d_resolved_min).
/// Throws rubble::InputError for a non-positive diameter, mass or density, a negative
/// d_resolved_min (0 is allowed: the budget or max_progeny then ends the generation), t10
/// outside [0,1],
/// or max_progeny < 1.
Progeny sample_progeny(const TavaresParams& p, double mother_diameter, double mother_mass,
                       double density, double t10, double d_resolved_min, std::uint64_t seed,
                       std::uint64_t event);

/// Positions of the fragments relative to the mother's centre, in the order of `diameters`.
/// Largest first, each fragment of radius r <= R is tried at `tries` uniform random points
/// of the ball |p| <= R - r (so it lies inside the mother: |p| + r <= R) and put where the
/// summed overlap depth with the fragments already placed is least (the first point with
/// none is taken at once). Overlaps stay possible, as in the paper ("packed in the mother
/// particle to overlap to some extent"). A fragment with r >= R is put at the centre.
/// Deterministic from (seed, event): try t of the k-th largest uses stream
/// kPackStream + k tries + t, counter = event.
std::vector<Vec3> pack_progeny(const std::vector<double>& diameters, double mother_radius,
                               std::uint64_t seed, std::uint64_t event, int tries = 24);

} // namespace rubble::breakage
