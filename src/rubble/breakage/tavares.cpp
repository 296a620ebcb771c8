#include "rubble/breakage/tavares.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <numeric>
#include <stdexcept>
#include <string>

#include <boost/math/special_functions/beta.hpp>
#include <boost/math/special_functions/erf.hpp>
#include <boost/math/tools/roots.hpp>
#include <fmt/format.h>

#include "rubble/core/error.hpp"

namespace rubble::breakage {

namespace {

constexpr double kPi = std::numbers::pi;

[[noreturn]] void bad(const std::string& what) { throw InputError("tavares: " + what); }

void require(bool ok, const char* field, double value, const char* range) {
  if (!ok || std::isnan(value)) bad(fmt::format("{} = {} is out of range (must be {})", field, value, range));
}

double sphere_mass(double rho, double d) { return rho * kPi * d * d * d / 6.0; }

} // namespace

// ------------------------------------------------------------------------ parameters

TavaresParams TavaresParams::paper(std::string_view rock) {
  std::string name(rock);
  for (char& ch : name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  // Table 6 of Doroszuk & Krol 2022, converted: d0, d_min mm -> m; A % -> fraction.
  // Shared by all three rocks: gamma 5, global damping time 0.5 s, global damping strength
  // 0.5 (= 50 %), local damping strength 1, phi 1.2, d_min 3 mm, E_min 1e-3 J, truncation 100.
  TavaresParams p;
  p.gamma = 5;
  p.global_damping_time = 0.5;
  p.global_damping_strength = 0.5;
  p.local_damping_strength = 1;
  p.phi = 1.2;
  p.d_min = 3e-3;
  p.e_min = 1.0e-3;
  p.truncation_ratio = 100;
  p.kp_kst = 0; // not in Table 6; see the header
  if (name == "sandstone") {
    p.e_inf = 23.61;
    p.d0 = 0.218e-3;
    p.sigma = 0.4;
    p.A = 0.339;
    p.b = 0.03;
    p.c_t = 0.2;
  } else if (name == "shale") {
    p.e_inf = 92.66;
    p.d0 = 0.036e-3;
    p.sigma = 0.3;
    p.A = 0.293;
    p.b = 0.02;
    p.c_t = 0.05;
  } else if (name == "dolomite") {
    p.e_inf = 76.19;
    p.d0 = 0.025e-3;
    p.sigma = 0.3;
    p.A = 0.279;
    p.b = 0.02;
    p.c_t = 0.1;
  } else {
    bad(fmt::format("no Table 6 parameters for rock '{}' (known: sandstone, shale, dolomite)", rock));
  }
  return p;
}

void validate(const TavaresParams& p) {
  require(p.gamma > 0, "gamma", p.gamma, "> 0");
  require(p.e_inf > 0 && std::isfinite(p.e_inf), "e_inf", p.e_inf, "> 0 J/kg");
  require(p.d0 >= 0 && std::isfinite(p.d0), "d0", p.d0, ">= 0 m");
  require(p.phi >= 0 && std::isfinite(p.phi), "phi", p.phi, ">= 0");
  require(p.sigma > 0 && std::isfinite(p.sigma), "sigma", p.sigma, "> 0");
  require(p.A > 0 && p.A <= 1, "A", p.A, "a fraction in (0, 1]; Table 6's percent / 100");
  require(p.b > 0 && std::isfinite(p.b), "b", p.b, "> 0");
  require(p.d_min >= 0, "d_min", p.d_min, ">= 0 m");
  require(p.e_min >= 0, "e_min", p.e_min, ">= 0 J");
  require(p.c_t >= 0 && p.c_t <= 1, "c_t", p.c_t, "in [0, 1]");
  require(p.truncation_ratio > 0 && std::isfinite(p.truncation_ratio), "truncation_ratio",
          p.truncation_ratio, "> 0");
  require(p.kp_kst >= 0 && std::isfinite(p.kp_kst), "kp_kst", p.kp_kst, ">= 0");
  require(p.global_damping_time >= 0, "global_damping_time", p.global_damping_time, ">= 0 s");
  require(p.global_damping_strength >= 0 && p.global_damping_strength <= 1, "global_damping_strength",
          p.global_damping_strength, "a fraction in [0, 1]");
  require(p.local_damping_strength >= 0 && p.local_damping_strength <= 1, "local_damping_strength",
          p.local_damping_strength, "a fraction in [0, 1]");
  for (std::size_t i = 0; i < kTnFitSizes.size(); ++i) {
    const std::string a = fmt::format("tn_alpha[{}] (n = {})", i, kTnFitSizes[i]);
    const std::string b = fmt::format("tn_beta[{}] (n = {})", i, kTnFitSizes[i]);
    require(p.tn_alpha[i] > 0 && std::isfinite(p.tn_alpha[i]), a.c_str(), p.tn_alpha[i], "> 0");
    require(p.tn_beta[i] > 0 && std::isfinite(p.tn_beta[i]), b.c_str(), p.tn_beta[i], "> 0");
  }
  require(p.max_progeny >= 1, "max_progeny", p.max_progeny, ">= 1");
}

double effective_collision_energy(const TavaresParams& p, double e_normal, double e_tangential) {
  return e_normal + p.c_t * e_tangential;
}

// ------------------------------------------------------------- fracture energy, eqs 1-3

double median_fracture_energy(const TavaresParams& p, double d) {
  // Eq 3. d0/d is a ratio of two lengths in metres; the unit cancels.
  return p.e_inf / (1.0 + p.kp_kst) * (1.0 + std::pow(p.d0 / d, p.phi));
}

double max_fracture_energy(const TavaresParams& p, double d) {
  return p.truncation_ratio * median_fracture_energy(p, d);
}

double median_of_fracture_energy(const TavaresParams& p, double d) {
  const double e50 = median_fracture_energy(p, d);
  const double emax = p.truncation_ratio * e50;
  return emax * e50 / (emax + e50);
}

double fracture_energy_cdf(const TavaresParams& p, double d, double E) {
  if (!(E > 0)) return 0.0;
  const double e50 = median_fracture_energy(p, d);
  const double emax = p.truncation_ratio * e50;
  if (E >= emax) return 1.0;
  const double estar = emax * E / (emax - E); // eq 2
  const double z = (std::log(estar) - std::log(e50)) / p.sigma;
  // eq 1 as 1/2 erfc(-z/sqrt 2): the same function, accurate in the lower tail too
  return 0.5 * boost::math::erfc(-z / std::numbers::sqrt2);
}

double sample_fracture_energy(const TavaresParams& p, double d, double u) {
  if (!(u > 0.0 && u < 1.0))
    throw std::invalid_argument(fmt::format("tavares: sample_fracture_energy needs u in (0,1), got {}", u));
  const double e50 = median_fracture_energy(p, d);
  const double emax = p.truncation_ratio * e50;
  // z = sqrt(2) erf^-1(2u - 1), through erfc^-1 of the nearer tail (1 - u is exact for u >= 1/2)
  const double z = u < 0.5 ? -std::numbers::sqrt2 * boost::math::erfc_inv(2.0 * u)
                           : std::numbers::sqrt2 * boost::math::erfc_inv(2.0 * (1.0 - u));
  const double estar = e50 * std::exp(p.sigma * z);
  // invert eq 2: E = E_max E* / (E_max + E*), written so that E* = inf gives E_max
  double E = emax / (1.0 + emax / estar);
  if (E >= emax) E = std::nextafter(emax, 0.0);
  return E;
}

double uniform_open(const CounterRng& rng, std::uint64_t index) {
  // uniform() is k 2^-53 with k < 2^53; (2 floor(k/2) + 1) 2^-53 is exact, in [2^-53, 1 - 2^-53]
  const auto k = static_cast<std::uint64_t>(rng.uniform(index) * 0x1.0p53);
  return static_cast<double>(2 * (k >> 1) + 1) * 0x1.0p-53;
}

// ----------------------------------------------------------------- damage, eqs 4-5

double damage(double gamma, double e_ratio) {
  if (!(gamma > 0)) bad(fmt::format("damage: gamma = {} must be > 0", gamma));
  if (std::isnan(e_ratio)) bad("damage: e_ratio is NaN");
  if (e_ratio <= 0) return 0.0;
  if (e_ratio >= 1) return 1.0;
  const double a = 2.0 * gamma / 5.0;
  const double c = 2.0 * gamma * e_ratio;
  // f(D) = D - [2 gamma e / (2 gamma + 5 - 5 D)]^a: concave on [0,1], f(0) < 0 < f(1)
  const auto f = [&](double D) { return D - std::pow(c / (2.0 * gamma + 5.0 - 5.0 * D), a); };
  const double f0 = f(0.0);
  const double f1 = f(1.0); // = 1 - e_ratio^a
  if (f0 >= 0) return 0.0;  // the right side underflowed: D below the smallest double
  if (f1 <= 0) return 1.0;  // e_ratio^a rounds to 1
  std::uintmax_t iters = 200;
  const auto r = boost::math::tools::toms748_solve(f, 0.0, 1.0, f0, f1,
                                                   boost::math::tools::eps_tolerance<double>(52), iters);
  return std::abs(f(r.first)) <= std::abs(f(r.second)) ? r.first : r.second;
}

double weakened_fracture_energy(double ef, double D) { return ef * (1.0 - D); }

// ------------------------------------------------------------------------- t10, eq 6

// Which form of eq 6, and why RelativeE50 is the default (docs/breakage.md, "Eq 6", has the
// full argument and what could be verified).
//  * Provenance. The seed paper adopted its Table 6 set from its tests and "the literature
//    data on petrographically similar rocks, which were already modeled using the Tavares
//    Breakage Model [35,36]" (section 2.3): Tavares 2007 (Handb. Powder Technol. 12, 3-68) and
//    Carvalho & Tavares 2013 (Miner. Eng. 43-44, 91-101). In the UFRJ/Tavares literature
//    (Tavares & Carvalho 2009, Miner. Eng. 22, 650-659; Carvalho & Tavares 2013; Tavares et
//    al. 2021, Powder Technol. 392, in DEM) the breakage index is t10 = A [1 - exp(-b' e/E_50)],
//    b' dimensionless and E_50 the median fracture energy of the particle's size, which makes
//    one (A, b') serve all sizes. Table 6 lists b as [-], as b' is. (Those papers' texts were
//    not available in stored copies; the form is cited as that literature reports it.)
//  * Units rule out the JK form A [1 - exp(-b E_cs)] (E_cs in kWh/t): read in t/kWh,
//    b = 0.02-0.03 gives A b = 0.6-1.0, far harder than any drop-weight-tested ore (A b of tens
//    to a few hundred); read in kg/J (72-108 t/kWh) A b = 2000-3700, and t10 would be within
//    1 % of A for every impact above ~150 J/kg (v ~ 17 m/s).
//  * Magnitudes. Table 6 sandstone (E_50 = 23.8 J/kg at 10 mm), hammer-tip impacts of
//    20-50 m/s: e = v^2/2 = 200-1250 J/kg, e/E_50 = 8-52, t10 = 0.339 [1 - exp(-0.03 x
//    8...52)] = 7.5-26 %, the range hammer crushers produce; at the threshold (e ~ E_50)
//    t10 ~ 1 %, a particle that barely breaks splits into a few large pieces.
//  * Relative (E_f of the particle, as printed) gives t10 of the same order for a fresh
//    particle (E_f ~ E_50) but makes a damaged particle (small E_f) shatter finely under a weak
//    blow; the cited form uses the size's median, so E_f is read as shorthand for it. Relative
//    is kept as an option for comparison.
double t10(const TavaresParams& p, double e_specific, double ef_specific, double e50) {
  if (!(e_specific > 0)) return 0.0;
  double x = 0;
  switch (p.t10_form) {
  case T10Form::Specific: x = p.b * e_specific; break;
  case T10Form::Relative: x = p.b * e_specific / ef_specific; break;
  case T10Form::RelativeE50: x = p.b * e_specific / e50; break;
  }
  if (!(x > 0)) return 0.0;
  return p.A * -std::expm1(-x);
}

// -------------------------------------------------------------------- t-family, PSD

std::vector<double> tn_curve(const TavaresParams& p, double t10v) {
  if (!(t10v >= 0 && t10v <= 1)) bad(fmt::format("t10 = {} must be a fraction in [0, 1]", t10v));
  std::vector<double> out(kTnSizes.size());
  std::size_t fit = 0;
  for (std::size_t i = 0; i < kTnSizes.size(); ++i) {
    const double n = kTnSizes[i];
    if (n == 10) {
      out[i] = t10v;
      continue;
    }
    double t = 0;
    if (p.t_family == TFamily::IncompleteBeta) {
      t = boost::math::ibeta(p.tn_alpha[fit], p.tn_beta[fit], t10v);
    } else {
      // 1 - (1 - t10)^(9/(n-1)), through log1p/expm1 for small t10
      t = t10v >= 1 ? 1.0 : -std::expm1(9.0 / (n - 1.0) * std::log1p(-t10v));
    }
    out[i] = std::clamp(t, 0.0, 1.0);
    ++fit;
  }
  return out;
}

ProgenyCurve::ProgenyCurve(const TavaresParams& p, double t10v) {
  const auto tn = tn_curve(p, t10v); // n = 2, 4, 10, 25, 50, 75
  x_ = {1.0 / 75, 1.0 / 50, 1.0 / 25, 1.0 / 10, 1.0 / 4, 1.0 / 2, 1.0};
  P_ = {tn[5], tn[4], tn[3], tn[2], tn[1], tn[0], 1.0};
  for (int k = 1; k < kKnots; ++k) P_[k] = std::max(P_[k], P_[k - 1]); // monotone in x
  for (int k = 0; k < kKnots; ++k) lx_[k] = std::log(x_[k]);
  for (int j = 0; j + 1 < kKnots; ++j) s_[j] = (P_[j + 1] - P_[j]) / (lx_[j + 1] - lx_[j]);
  // Schuhmann tail through t_75 and t_50, at least 0.1 so that P -> 0 as x -> 0
  m_ = P_[0] > 0 ? std::max(std::log(P_[1] / P_[0]) / std::log(x_[1] / x_[0]), 0.1) : 1.0;
  G_[kKnots - 1] = 0;
  for (int j = kKnots - 2; j >= 0; --j)
    G_[j] = G_[j + 1] + s_[j] * (1.0 / (x_[j] * x_[j] * x_[j]) - 1.0 / (x_[j + 1] * x_[j + 1] * x_[j + 1])) / 3.0;
}

double ProgenyCurve::passing(double x) const {
  if (!(x > 0)) return 0.0;
  if (x >= 1) return 1.0;
  if (x < x_[0]) return P_[0] > 0 ? P_[0] * std::pow(x / x_[0], m_) : 0.0;
  int j = 0;
  while (j + 2 < kKnots && x > x_[j + 1]) ++j;
  return std::min(P_[j] + s_[j] * (std::log(x) - lx_[j]), P_[j + 1]);
}

double ProgenyCurve::size_at(double q) const {
  if (!(q > 0)) return 0.0;
  if (q <= P_[0]) return x_[0] * std::pow(q / P_[0], 1.0 / m_);
  for (int j = 1; j < kKnots; ++j) {
    if (P_[j] >= q) // P_[j-1] < q <= P_[j], so s_[j-1] > 0
      return std::clamp(std::exp(lx_[j - 1] + (q - P_[j - 1]) / s_[j - 1]), x_[j - 1], x_[j]);
  }
  return 1.0;
}

double ProgenyCurve::tail_integral(double x) const {
  // integral from x to x0 of P'(y) y^-3 dy with P = P0 (y/x0)^m: C y^(m-4), C = m P0 / x0^m
  if (!(P_[0] > 0) || x >= x_[0]) return 0.0;
  const double x0 = x_[0];
  const double C = m_ * P_[0] / std::pow(x0, m_);
  if (std::abs(m_ - 3.0) < 1e-9) return C * std::log(x0 / x);
  return C * (std::pow(x, m_ - 3.0) - std::pow(x0, m_ - 3.0)) / (3.0 - m_);
}

double ProgenyCurve::number_above(double x) const {
  if (x >= 1) return 0.0;
  if (x < x_[0]) return G_[0] + tail_integral(std::max(x, 0.0));
  int j = 0;
  while (j + 2 < kKnots && x > x_[j + 1]) ++j;
  const double xe = x_[j + 1];
  return G_[j + 1] + s_[j] * (1.0 / (x * x * x) - 1.0 / (xe * xe * xe)) / 3.0;
}

double ProgenyCurve::size_at_number(double g) const {
  if (!(g > 0)) return 1.0;
  if (g > G_[0]) { // in the tail below x0
    if (!(P_[0] > 0)) return 0.0;
    const double h = g - G_[0];
    const double x0 = x_[0];
    const double C = m_ * P_[0] / std::pow(x0, m_);
    if (std::abs(m_ - 3.0) < 1e-9) return x0 * std::exp(-h / C);
    const double v = std::pow(x0, m_ - 3.0) + h * (3.0 - m_) / C; // = x^(m-3)
    if (!(v > 0)) return 0.0; // m > 3: finitely many fragments in all; g unreachable
    return std::min(std::pow(v, 1.0 / (m_ - 3.0)), x0);
  }
  // first knot (from the fine end) with G <= g
  int jl = 0;
  while (jl < kKnots && G_[jl] > g) ++jl;
  if (jl == 0) return P_[0] > 0 ? x_[0] : 0.0; // G_[0] == g exactly
  const int j = jl - 1; // G_[j] > g >= G_[j+1]: segment j is not flat
  const double xe = x_[j + 1];
  const double inv3 = 1.0 / (xe * xe * xe) + 3.0 * (g - G_[j + 1]) / s_[j];
  return std::clamp(1.0 / std::cbrt(inv3), x_[j], x_[j + 1]);
}

double progeny_passing(const TavaresParams& p, double t10v, double x) {
  return ProgenyCurve(p, t10v).passing(x);
}

// ------------------------------------------------------------------ progeny sampling

Progeny sample_progeny(const TavaresParams& p, double D, double M, double rho, double t10v,
                       double d_resolved_min, std::uint64_t seed, std::uint64_t event) {
  require(D > 0 && std::isfinite(D), "mother_diameter", D, "> 0 m");
  require(M > 0 && std::isfinite(M), "mother_mass", M, "> 0 kg");
  require(rho > 0 && std::isfinite(rho), "density", rho, "> 0 kg/m^3");
  require(t10v >= 0 && t10v <= 1, "t10", t10v, "a fraction in [0, 1]");
  require(d_resolved_min >= 0, "d_resolved_min", d_resolved_min, ">= 0 m");
  require(p.max_progeny >= 1, "max_progeny", p.max_progeny, ">= 1");

  const ProgenyCurve curve(p, t10v);
  const double mD = sphere_mass(rho, D); // mass of a fragment of size ratio 1
  const double x_lo = d_resolved_min / D;
  Progeny out;
  double L = M;                                    // budget not yet given out [kg]
  double c = std::min(1.0, std::cbrt(M / mD));     // ceiling: largest size ratio allowed
  double c_stop = x_lo;                            // where the fines' curve part ends
  const double G_lo = curve.number_above(x_lo);

  for (std::uint64_t k = 0;; ++k) {
    if (out.diameters.size() >= static_cast<std::size_t>(p.max_progeny)) {
      c_stop = c;
      break;
    }
    if (!(L > 0)) break;
    if (c <= x_lo) {
      c_stop = c;
      break;
    }
    const double Pc = curve.passing(c);
    if (!(Pc > 0)) { // no curve mass below the ceiling: the remainder is one piece
      const double x = std::min(c, std::cbrt(L / mD));
      if (x >= x_lo && x > 0) out.diameters.push_back(x * D);
      c_stop = 0;
      break;
    }
    const double Gc = curve.number_above(c);
    const double delta = Pc * mD / L; // G-width of a band holding one expected fragment
    double u[4];
    CounterRng(seed, kProgenyStream + k).uniform4(event, u);
    if (G_lo - Gc <= delta) { // last band: fewer than one expected fragment above x_lo
      if (u[1] * delta < G_lo - Gc) {
        const double x = std::clamp(curve.size_at_number(Gc + u[0] * (G_lo - Gc)), x_lo, c);
        out.diameters.push_back(x * D);
      }
      c_stop = x_lo;
      break;
    }
    const double s = curve.size_at_number(Gc + delta);
    const double x = std::clamp(curve.size_at_number(Gc + u[0] * delta), s, c);
    const double d = x * D;
    out.diameters.push_back(d);
    L -= sphere_mass(rho, d);
    c = s;
    const double c_fill = L > 0 ? std::cbrt(L / mD) : 0.0; // the largest piece L can make
    if (c_fill < s) {
      // The rest cannot reach the next band's top: its target mass in (c_fill, s] cannot be
      // placed. With probability q = 1 - P(c_fill)/P(s) the whole rest becomes one piece of
      // size c_fill (standing in for that mass); otherwise it follows the curve below
      // c_fill. Both keep the expected mass passing every x < c_fill exact.
      const double Ps = curve.passing(s);
      const double q = Ps > 0 ? 1.0 - curve.passing(c_fill) / Ps : 0.0;
      if (u[2] < q) {
        if (c_fill >= x_lo && c_fill > 0 && out.diameters.size() < static_cast<std::size_t>(p.max_progeny))
          out.diameters.push_back(c_fill * D);
        c_stop = c_fill;
        break;
      }
      c = c_fill;
    }
  }

  // exact balance: the fines are the remainder
  double sum = 0;
  for (double d : out.diameters) sum += sphere_mass(rho, d);
  out.fines_mass = std::max(M - sum, 0.0); // negative only by rounding (each fragment fits L)
  if (out.fines_mass > 0) {
    // the mass median of the curve below where generation stopped; where the curve has no
    // mass there (the remainder rule, or rounding), the size of one sphere of the fines' mass
    const double Pstop = curve.passing(c_stop);
    out.fines_diameter = Pstop > 0 ? D * curve.size_at(0.5 * Pstop)
                                   : std::min(D, std::cbrt(6.0 * out.fines_mass / (rho * kPi)));
    out.fines_ceiling = Pstop > 0 ? D * c_stop : 0.0;
  }
  std::sort(out.diameters.begin(), out.diameters.end(), std::greater<>());
  return out;
}

// ------------------------------------------------------------------- packing progeny

std::vector<Vec3> pack_progeny(const std::vector<double>& diameters, double R, std::uint64_t seed,
                               std::uint64_t event, int tries) {
  require(R > 0 && std::isfinite(R), "mother_radius", R, "> 0 m");
  require(tries >= 1, "tries", tries, ">= 1");
  for (double d : diameters) require(d >= 0 && std::isfinite(d), "fragment diameter", d, ">= 0 m");
  const std::size_t n = diameters.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return diameters[a] > diameters[b]; });
  std::vector<Vec3> pos(n);
  std::vector<std::size_t> placed;
  placed.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = order[k];
    const double r = 0.5 * diameters[i];
    if (r >= R) {
      pos[i] = {0, 0, 0};
      placed.push_back(i);
      continue;
    }
    const double reach = R - r; // |p| <= R - r keeps the fragment inside
    Vec3 best{0, 0, 0};
    double best_ov = std::numeric_limits<double>::infinity();
    for (int t = 0; t < tries; ++t) {
      double u[4];
      CounterRng(seed, kPackStream + k * static_cast<std::uint64_t>(tries) + static_cast<std::uint64_t>(t))
          .uniform4(event, u);
      const double z = 1.0 - 2.0 * u[0];
      const double ph = 2.0 * kPi * u[1];
      const double sxy = std::sqrt(std::max(0.0, 1.0 - z * z));
      const double rad = reach * std::cbrt(u[2]);
      const Vec3 q{rad * sxy * std::cos(ph), rad * sxy * std::sin(ph), rad * z};
      double ov = 0;
      for (std::size_t j : placed) {
        const double gap = norm(q - pos[j]) - r - 0.5 * diameters[j];
        if (gap < 0) ov -= gap;
      }
      if (ov < best_ov) {
        best_ov = ov;
        best = q;
        if (ov == 0) break;
      }
    }
    pos[i] = best;
    placed.push_back(i);
  }
  return pos;
}

} // namespace rubble::breakage
