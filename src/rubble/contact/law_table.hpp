#pragma once
/// \file
/// The contact laws a run can choose: one row per law, in the order of RollingModel's values
/// (the scenario's `contact.rolling` picks the row). The force loop is instantiated once per
/// row (Simulation::compute_forces), so adding a law is one slot file and one row here.
/// The sibling law of young fragments is not a choice: it is fixed (SiblingLaw).
#include <tuple>

#include "rubble/contact/contact_law.hpp"
#include "rubble/contact/damping.hpp"
#include "rubble/contact/normal.hpp"
#include "rubble/contact/rolling.hpp"
#include "rubble/contact/tangential.hpp"
#include "rubble/contact/twisting.hpp"

namespace rubble {

/// EDEM's Hertz-Mindlin (no-slip) with one of the rolling models.
template <RollingModel RM>
using HertzMindlin = ContactLaw<HertzNormal, TsujiDamping, MindlinTangential, Rolling<RM>, NoTwisting>;

/// Young sibling fragments (contact/sibling.hpp): the scaled Hertz spring, critically damped,
/// no tangential or rolling force.
using SiblingLaw = ContactLaw<ScaledHertzNormal, CriticalDamping, NoTangential, Rolling<RollingModel::None>, NoTwisting>;

/// The table: row k is the law of RollingModel value k.
using ContactLawTable = std::tuple<HertzMindlin<RollingModel::None>,        // 0 off
                                   HertzMindlin<RollingModel::CdtRelative>, // 1 cdt_relative
                                   HertzMindlin<RollingModel::Epsd>,        // 2 epsd2
                                   HertzMindlin<RollingModel::CdtEdem>,     // 3 cdt_edem
                                   HertzMindlin<RollingModel::CdtLiggghts>  // 4 cdt_liggghts
                                   >;
inline constexpr std::size_t kNumContactLaws = std::tuple_size_v<ContactLawTable>;
template <std::size_t K> using ContactLawRow = std::tuple_element_t<K, ContactLawTable>;

/// Each row's rolling slot is the model of its index, so the table, kRollingChoices and the
/// rolling traits cannot disagree.
static_assert(kNumContactLaws == kNumRollingModels);
static_assert([]<std::size_t... K>(std::index_sequence<K...>) {
  return (std::is_same_v<typename ContactLawRow<K>::rolling, Rolling<static_cast<RollingModel>(K)>> && ...);
}(std::make_index_sequence<kNumContactLaws>{}));

} // namespace rubble
